/* rx.h: the RenderMan "Rt" value types that shadeop plugins use.
 *
 * Source-compatible with the rx.h / ri.h type names that DSO shadeops written
 * for other RenderMan renderers include (RtFloat, RtPoint, RtColor, RtMatrix,
 * RtString ...). Only types are provided; the renderer query functions of
 * other renderers (RxOption, RxNoise ...) are not. Plain C, usable from C and
 * C++ plugins. The types live in the global namespace on purpose: plugin code
 * written for other renderers names them unqualified.
 */
#ifndef SHL_RX_H
#define SHL_RX_H

#ifndef SHL_RT_TYPES_DEFINED
#define SHL_RT_TYPES_DEFINED
typedef short RtBoolean;
typedef int RtInt;
typedef float RtFloat;
typedef char* RtToken;
typedef char* RtString;
typedef void* RtPointer;
typedef void RtVoid;
typedef RtFloat RtColor[3];
typedef RtFloat RtPoint[3];
typedef RtFloat RtVector[3];
typedef RtFloat RtNormal[3];
typedef RtFloat RtHpoint[4];
typedef RtFloat RtMatrix[4][4];
typedef RtFloat RtBasis[4][4];
typedef RtFloat RtBound[6];
#define RI_FALSE 0
#define RI_TRUE 1
#endif

#endif /* SHL_RX_H */
