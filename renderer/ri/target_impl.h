// Implementation detail of target.h: packing typed arguments into RiArgs.
#pragma once

#include <tuple>
#include <type_traits>

namespace shl::ri {
namespace detail {

inline void PackArg(RiArg& a, float v) { a.kind = ArgKind::Float, a.f = v; }
inline void PackArg(RiArg& a, int v) { a.kind = ArgKind::Int, a.i = v; }
inline void PackArg(RiArg& a, std::string_view v) { a.kind = ArgKind::String, a.s.assign(v); }
inline void PackArg(RiArg& a, const Handle& h) {
  a.kind = ArgKind::Handle, a.s = h.name, a.i = h.numeric ? 1 : 0;
}
inline void PackArg(RiArg& a, Floats v) { a.kind = ArgKind::FloatArray, a.floats.assign(v.begin(), v.end()); }
inline void PackArg(RiArg& a, Ints v) { a.kind = ArgKind::IntArray, a.ints.assign(v.begin(), v.end()); }
inline void PackArg(RiArg& a, Strings v) { a.kind = ArgKind::StringArray, a.strings.assign(v.begin(), v.end()); }
inline void PackArg(RiArg& a, const Matrix& m) { a.kind = ArgKind::Matrix, a.floats.assign(m.begin(), m.end()); }
inline void PackArg(RiArg& a, const Bound& b) { a.kind = ArgKind::Bound, a.floats.assign(b.begin(), b.end()); }
inline void PackArg(RiArg& a, const Basis& b) {
  a.kind = ArgKind::Basis, a.s = b.name, a.floats.assign(b.matrix.begin(), b.matrix.end());
}

}  // namespace detail

template <typename Tuple>
void GenericTarget::Emit(RequestId id, const Tuple& args) {
  RiRequest& r = scratch_;
  r.id = id;
  r.args.clear();
  r.params.params.clear();
  std::apply(
      [&](const auto&... a) {
        auto one = [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, ParamList>) {
            r.params = v;
          } else {
            detail::PackArg(r.args.emplace_back(), v);
          }
        };
        (void)one;
        (one(a), ...);
      },
      args);
  Request(r);
}

}  // namespace shl::ri
