// Retained geometry: ObjectBegin/ObjectEnd record the requests of the
// block; ObjectInstance replays them as if they were written there, inside
// an attribute block. So an instance's primitives take the transformation
// and attributes current at the ObjectInstance (PRMan's and Aqsis'
// behaviour), and the transformations and attributes inside the block
// apply on top of them.
#include "renderer/reyes/rayinstances.h"
#include "renderer/reyes/renderer.h"
#include "renderer/ri/requests.h"

namespace shl::reyes {
namespace {

// Instances of instances (and procedurals inside them) deeper than this are
// a definition that instances itself.
constexpr int kMaxExpansionDepth = 32;

}  // namespace

void Renderer::ObjectBegin(const ri::Handle& handle) {
  recording_ = std::make_shared<ObjectDefinition>();
  recordingHandle_ = handle.name;
  recordingDepth_ = 0;
}

// Reached only outside a definition (inside one, Intercept takes it): the
// front end has already reported the unmatched ObjectEnd.
void Renderer::ObjectEnd() {}

bool Renderer::Intercept(const ri::RiRequest& request) {
  if (expandingWhileRendering_ && RefusedWhileRendering(request)) return true;  // --- lazyproc
  if (!recording_) return false;
  if (request.id == ri::RequestId::ObjectBegin) {
    Warn("ObjectBegin: nested inside the definition of object \"" + recordingHandle_ + "\"");
    ++recordingDepth_;
  } else if (request.id == ri::RequestId::ObjectEnd && recordingDepth_-- == 0) {
    objects_[recordingHandle_] = std::move(recording_);
    recording_.reset();
    return true;
  }
  if (request.id != ri::RequestId::ArchiveRecord) recording_->requests.emplace_back(request, Where());
  return true;
}

void Renderer::ObjectInstance(const ri::Handle& handle) {
  auto it = objects_.find(handle.name);
  if (it == objects_.end()) return Warn("ObjectInstance: no object \"" + handle.name + "\" defined");
  if (expansionDepth_ >= kMaxExpansionDepth)
    return Warn("ObjectInstance \"" + handle.name + "\": instances nested deeper than " +
                std::to_string(kMaxExpansionDepth) + " (an object instancing itself?), skipped");
  const std::shared_ptr<const ObjectDefinition> object = it->second;  // kept alive if redefined inside
  // The primitives of the outermost instance are tagged with their object
  // and the instance's transform: the ray scene traces them as an Embree
  // instance of one prototype per object.
  const bool outermost = !rayInstance_;
  if (outermost) rayInstance_ = NewRayInstance(object);
  Instance(*object);
  if (outermost) rayInstance_.reset();
}

void Renderer::Instance(const ObjectDefinition& object) {
  const SourceLocation* call = WhereSet();
  ++expansionDepth_;
  AttributeBegin();
  for (const auto& [request, where] : object.requests) {
    SetWhere(&where);  // messages name the line inside the definition
    ri::Deliver(*this, request);
  }
  SetWhere(call);
  AttributeEnd();
  --expansionDepth_;
}

}  // namespace shl::reyes
