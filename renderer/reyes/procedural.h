// Procedural primitives (RISpec 3.2 section 5.7) evaluated lazily: a
// Procedural request becomes a ProceduralPrimitive that is only its bound
// until a bucket reaches it. The frame's split tree (splittree.h) then
// "splits" it, which runs the procedural (through the Expander the renderer
// gave it, in the attribute and transform state of the request) and hands
// the primitives it made to the tree as the procedural's pieces, two
// halves at a time as a polygon mesh does (polygonmesh.h), so that pieces
// keep one bit of split path per level and stay unique. What a procedural
// made is released with its split-tree nodes after its last bucket; a
// procedural whose bound reaches no bucket never runs.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "renderer/reyes/aggregate.h"
#include "renderer/ri/ri.h"
#include "renderer/ri/target.h"
#include "util/error.h"

namespace shl::reyes {

// A DSO procedural's own subdivide and free functions (Procedural
// "DynamicLoad", or RiProcedural called by such a DSO with functions of its
// own), and the library that holds them (kept loaded while data lives).
struct ProceduralFunctions {
  RtProcSubdivFunc subdivide = nullptr;
  RtProcFreeFunc free = nullptr;
  RtPointer data = nullptr;
  std::shared_ptr<void> library;
  ProceduralFunctions() = default;
  ProceduralFunctions(const ProceduralFunctions&) = delete;
  ProceduralFunctions& operator=(const ProceduralFunctions&) = delete;
  // RISpec: the free function is called once the renderer no longer needs
  // the data, whether the procedural ran or not.
  ~ProceduralFunctions() {
    if (free && data) free(data);
  }
};

// What a Procedural request asked for, with where it was made.
struct ProceduralCall {
  std::string func;               // "DelayedReadArchive", "RunProgram", "DynamicLoad", or "" for functions
  std::vector<std::string> args;  // the request's strings (DynamicLoad: the resolved DSO path first)
  ri::Bound bound{};              // object space
  SourceLocation where;
  int depth = 0;  // procedurals and instances being expanded around the request
  std::shared_ptr<ProceduralFunctions> functions;  // func "": subdivide this data
};

class ProceduralPrimitive;
// Runs a procedural in the state its placeholder (attributes, transform,
// motion, instance) recorded, and returns the primitives it made.
using ProceduralExpander = std::function<std::vector<std::unique_ptr<Primitive>>(const ProceduralPrimitive&)>;

// What a placeholder and the ranges of its expansion share.
struct ProceduralExpansion {
  ProceduralCall call;
  ProceduralExpander expand;
  std::once_flag once;
  std::vector<std::unique_ptr<Primitive>> made;  // each moved out when its range of one is split
  // Camera-space bounds (displaced, over motion) of the ranges [lo, hi) of
  // two pieces or more, at index (lo + hi) / 2, and of each piece.
  std::vector<Box> rangeBounds, pieceBounds;
};

class ProceduralPrimitive : public AggregatePrimitive {
 public:
  std::shared_ptr<ProceduralExpansion> expansion;
  int lo = -1, hi = -1;  // a range of expansion->made; -1: the unexpanded procedural

  const ProceduralCall& Call() const { return expansion->call; }
  Box CameraBound() const override;
  // The first split runs the procedural.
  void Split(bool alongU, std::vector<std::unique_ptr<Primitive>>& out) const override;

 private:
  void Expand() const;
  void AddRange(int a, int b, std::vector<std::unique_ptr<Primitive>>& out) const;
};

// The unexpanded procedural, if p is one (not one of its ranges).
const ProceduralPrimitive* AsUnexpandedProcedural(const Primitive& p);

}  // namespace shl::reyes
