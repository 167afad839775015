#include "renderer/ri/requests.h"

#include <algorithm>
#include <cstring>
#include <type_traits>
#include <unordered_map>
#include <utility>

#include "util/basis.h"

namespace shl::ri {

namespace {

template <typename T>
constexpr ArgKind KindOf() {
  using U = std::remove_cvref_t<T>;
  if constexpr (std::is_same_v<U, float>) return ArgKind::Float;
  else if constexpr (std::is_same_v<U, int>) return ArgKind::Int;
  else if constexpr (std::is_same_v<U, std::string_view>) return ArgKind::String;
  else if constexpr (std::is_same_v<U, Handle>) return ArgKind::Handle;
  else if constexpr (std::is_same_v<U, Floats>) return ArgKind::FloatArray;
  else if constexpr (std::is_same_v<U, Ints>) return ArgKind::IntArray;
  else if constexpr (std::is_same_v<U, Strings>) return ArgKind::StringArray;
  else if constexpr (std::is_same_v<U, Matrix>) return ArgKind::Matrix;
  else if constexpr (std::is_same_v<U, Bound>) return ArgKind::Bound;
  else if constexpr (std::is_same_v<U, Basis>) return ArgKind::Basis;
  else if constexpr (std::is_same_v<U, ParamList>) return ArgKind::Params;
  else static_assert(sizeof(U) == 0, "unsupported RiTarget argument type");
}

template <typename F>
struct Signature;
template <typename... A>
struct Signature<void (RiTarget::*)(A...)> {
  // One spare element so requests without arguments have a non-empty array.
  static constexpr ArgKind kinds[sizeof...(A) + 1] = {KindOf<A>()..., ArgKind::Float};
  static constexpr size_t count = sizeof...(A);
};

// Converts argument i of a generic request to the typed parameter T.
template <typename T>
decltype(auto) Get(const RiRequest& r, size_t i) {
  using U = std::remove_cvref_t<T>;
  if constexpr (std::is_same_v<U, ParamList>) return (r.params);
  else {
    const RiArg& a = r.args[i];
    if constexpr (std::is_same_v<U, float>) return a.f;
    else if constexpr (std::is_same_v<U, int>) return a.i;
    else if constexpr (std::is_same_v<U, std::string_view>) return std::string_view(a.s);
    else if constexpr (std::is_same_v<U, Handle>) return Handle{a.s, a.i != 0};
    else if constexpr (std::is_same_v<U, Floats>) return Floats(a.floats);
    else if constexpr (std::is_same_v<U, Ints>) return Ints(a.ints);
    else if constexpr (std::is_same_v<U, Strings>) return Strings(a.strings);
    else if constexpr (std::is_same_v<U, Matrix> || std::is_same_v<U, Bound>) {
      U m{};
      std::copy_n(a.floats.begin(), std::min(a.floats.size(), m.size()), m.begin());
      return m;
    } else if constexpr (std::is_same_v<U, Basis>) {
      Basis b;
      b.name = a.s;
      std::copy_n(a.floats.begin(), std::min<size_t>(a.floats.size(), 16), b.matrix.begin());
      return b;
    }
  }
}

template <typename F>
struct Caller;
template <typename... A>
struct Caller<void (RiTarget::*)(A...)> {
  template <size_t... I>
  static void Call(RiTarget& t, void (RiTarget::*fn)(A...), const RiRequest& r, std::index_sequence<I...>) {
    (t.*fn)(Get<A>(r, I)...);
  }
};

template <auto Fn>
void DispatchThunk(RiTarget& t, const RiRequest& r) {
  using F = decltype(Fn);
  Caller<F>::Call(t, Fn, r, std::make_index_sequence<Signature<F>::count>());
}

template <auto Fn>
constexpr std::span<const ArgKind> KindsOf() {
  using S = Signature<decltype(Fn)>;
  return std::span<const ArgKind>(S::kinds, S::count);
}

constexpr std::string_view RibName(std::string_view cxxName) {
  return cxxName == "Version" ? std::string_view("version") : cxxName;
}

const RequestInfo kRequests[] = {
#define SHL_RI_REQUEST(name, params, args) \
  {RequestId::name, RibName(#name), KindsOf<&RiTarget::name>(), &DispatchThunk<&RiTarget::name>},
#include "renderer/ri/requests.def"
#undef SHL_RI_REQUEST
};
static_assert(std::size(kRequests) == size_t(RequestId::Count));

}  // namespace

bool RiArg::operator==(const RiArg& o) const {
  if (kind != o.kind) return false;
  switch (kind) {
    case ArgKind::Float: return f == o.f;
    case ArgKind::Int: return i == o.i;
    case ArgKind::String: return s == o.s;
    case ArgKind::Handle: return s == o.s && (i != 0) == (o.i != 0);
    case ArgKind::IntArray: return ints == o.ints;
    case ArgKind::StringArray: return strings == o.strings;
    case ArgKind::Basis: return s == o.s && floats == o.floats;
    default: return floats == o.floats;
  }
}

const RequestInfo& GetRequestInfo(RequestId id) { return kRequests[size_t(id)]; }

const RequestInfo* FindRequest(std::string_view name) {
  static const auto* byName = [] {
    auto* m = new std::unordered_map<std::string_view, const RequestInfo*>();
    for (const RequestInfo& r : kRequests) (*m)[r.name] = &r;
    return m;
  }();
  auto it = byName->find(name);
  return it == byName->end() ? nullptr : it->second;
}

bool NamesShader(RequestId id) {
  switch (id) {
    case RequestId::Surface:
    case RequestId::Displacement:
    case RequestId::LightSource:
    case RequestId::AreaLightSource:
    case RequestId::Atmosphere:
    case RequestId::Interior:
    case RequestId::Exterior:
    case RequestId::Imager:
    case RequestId::Deformation:
    case RequestId::ShaderLayer: return true;
    default: return false;
  }
}

void Deliver(RiTarget& target, const RiRequest& r) {
  if (auto* g = dynamic_cast<GenericTarget*>(&target)) {
    g->Request(r);
    return;
  }
  if (target.Intercept(r)) return;
  GetRequestInfo(r.id).dispatch(target, r);
}

bool StandardBasis(std::string_view name, Matrix* m) {
  const CubicBasis* b = FindStandardBasis(name);
  if (!b) return false;
  if (m) std::memcpy(m->data(), b->m, sizeof(float) * 16);
  return true;
}

}  // namespace shl::ri
