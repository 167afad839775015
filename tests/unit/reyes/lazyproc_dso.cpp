// A DSO procedural for the lazyproc tests (Procedural "DynamicLoad"
// ["lazyproc_dso" "level half"]): a square of side 2 * half centred on the
// origin of the current space that subdivides into its four quarters, each
// an RiProcedural of this DSO's own functions, down to `level` 0, where a
// quarter is one RiPolygon. It counts the squares it subdivided and the
// data blocks not freed yet, for the tests to read through dlsym.
#include <cstdio>

#include "renderer/ri/ri.h"

namespace {

struct Square {
  int level;
  float x, y, half;
};

int gLive = 0;          // data blocks made and not freed yet
int gSubdivisions = 0;  // Subdivide calls

Square* NewSquare(int level, float x, float y, float half) {
  ++gLive;
  return new Square{level, x, y, half};
}

RtVoid FreeSquare(RtPointer data) {
  delete static_cast<Square*>(data);
  --gLive;
}

RtVoid SubdivideSquare(RtPointer data, RtFloat) {
  ++gSubdivisions;
  const Square& s = *static_cast<const Square*>(data);
  if (s.level == 0) {
    RtPoint p[4] = {{s.x - s.half, s.y - s.half, 0},
                    {s.x + s.half, s.y - s.half, 0},
                    {s.x + s.half, s.y + s.half, 0},
                    {s.x - s.half, s.y + s.half, 0}};
    RiPolygon(4, RI_P, static_cast<RtPointer>(p), RI_NULL);
    return;
  }
  const float h = s.half / 2;
  for (int k = 0; k < 4; ++k) {
    Square* q = NewSquare(s.level - 1, s.x + ((k & 1) ? h : -h), s.y + ((k & 2) ? h : -h), h);
    RtBound b = {q->x - h, q->x + h, q->y - h, q->y + h, 0, 0};
    RiProcedural(q, b, SubdivideSquare, FreeSquare);
  }
}

}  // namespace

extern "C" {

RtPointer ConvertParameters(RtString paramstr) {
  int level = 0;
  float half = 1;
  if (paramstr) std::sscanf(paramstr, "%d %f", &level, &half);
  return NewSquare(level, 0, 0, half);
}
RtVoid Subdivide(RtPointer data, RtFloat detail) { SubdivideSquare(data, detail); }
RtVoid Free(RtPointer data) { FreeSquare(data); }

int LazyprocLiveData() { return gLive; }
int LazyprocSubdivisions() { return gSubdivisions; }

}  // extern "C"
