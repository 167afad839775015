/* rx.h: the RenderMan "Rt" value types that shadeop plugins use.
 *
 * Source-compatible with the rx.h / ri.h type names that DSO shadeops written
 * for other RenderMan renderers include (RtFloat, RtPoint, RtColor, RtMatrix,
 * RtString ...) and the renderer services they call (RxNoise, RxAttribute,
 * RxOption, RxRendererInfo, RxTransform ...). The services are implemented
 * by the shading-language VM (renderer/sl/rx.cpp) for the plugin call in
 * progress on the calling thread and exported from executables that link
 * it; docs/plugins.md lists what each answers. Plain C, usable from C and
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

/* Renderer services. All return 0 on success and non-zero when the value
 * does not exist, does not fit or the service is not available. */
typedef enum {
  RxInfoFloat,
  RxInfoInteger,
  RxInfoStringV,
  RxInfoColor,
  RxInfoNormal,
  RxInfoVector,
  RxInfoPoint,
  RxInfoHPoint,
  RxInfoMPoint,
  RxInfoMatrix
} RxInfoType_t;

#ifdef __cplusplus
extern "C" {
#endif
/* Gradient noise in [0,1] of 1-4 input dimensions, 1 or 3 outputs (the
 * shading language's noise()). */
RtInt RxNoise(RtInt inDimension, RtFloat* in, RtInt outDimension, RtFloat* out);
RtInt RxPNoise(RtInt inDimension, RtFloat* in, RtFloat* period, RtInt outDimension, RtFloat* out);
RtInt RxCellNoise(RtInt inDimension, RtFloat* in, RtInt outDimension, RtFloat* out);
/* Named values of the current object / options / renderer. result holds
 * resultlen bytes; floats are returned as RxInfoFloat with resultcount
 * values, strings as RxInfoStringV (char* pointers valid until the next
 * query on the thread). */
RtInt RxAttribute(const char* name, RtPointer result, RtInt resultlen, RxInfoType_t* resulttype,
                  RtInt* resultcount);
RtInt RxOption(const char* name, RtPointer result, RtInt resultlen, RxInfoType_t* resulttype,
               RtInt* resultcount);
RtInt RxRendererInfo(const char* name, RtPointer result, RtInt resultlen, RxInfoType_t* resulttype,
                     RtInt* resultcount);
RtInt RxTextureInfo(const char* texture, const char* paramname, RtPointer result, RtInt resultlen,
                    RxInfoType_t* resulttype, RtInt* resultcount);
/* The matrix taking points from one named space to another (row vectors:
 * p' = p * M), and points transformed in place. time is ignored. */
RtInt RxTransform(RtToken fromspace, RtToken tospace, RtFloat time, RtMatrix result);
RtInt RxTransformPoints(RtToken fromspace, RtToken tospace, RtInt n, RtPoint p[], RtFloat time);
#ifdef __cplusplus
}
#endif

#endif /* SHL_RX_H */
