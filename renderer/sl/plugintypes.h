// Internal: shading-language types <-> the shadeop host's value types
// (shared by the compiler, which reads prototypes, and the VM, which calls).
#pragma once

#include "renderer/sl/ast.h"
#include "shadeops/host/prototype.h"

namespace shl::sl {

inline bool ToValueType(BaseType t, shadeop::ValueType& v) {
  switch (t) {
    case BaseType::Float: v = shadeop::ValueType::Float; return true;
    case BaseType::String: v = shadeop::ValueType::String; return true;
    case BaseType::Color: v = shadeop::ValueType::Color; return true;
    case BaseType::Point: v = shadeop::ValueType::Point; return true;
    case BaseType::Vector: v = shadeop::ValueType::Vector; return true;
    case BaseType::Normal: v = shadeop::ValueType::Normal; return true;
    case BaseType::Matrix: v = shadeop::ValueType::Matrix; return true;
    default: return false;
  }
}

inline BaseType FromValueType(shadeop::ValueType v) {
  switch (v) {
    case shadeop::ValueType::Float: return BaseType::Float;
    case shadeop::ValueType::String: return BaseType::String;
    case shadeop::ValueType::Color: return BaseType::Color;
    case shadeop::ValueType::Point: return BaseType::Point;
    case shadeop::ValueType::Vector: return BaseType::Vector;
    case shadeop::ValueType::Normal: return BaseType::Normal;
    case shadeop::ValueType::Matrix: return BaseType::Matrix;
    default: return BaseType::Void;
  }
}

}  // namespace shl::sl
