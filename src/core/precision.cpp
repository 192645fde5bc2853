#include "agronav/precision.hpp"

#include "agronav/cpu_isa.hpp"
#include "agronav/error.hpp"

namespace agronav {

std::string ToString(Precision precision) {
  switch (precision) {
    case Precision::kFloat32: return "fp32";
    case Precision::kBFloat16: return "bf16";
    case Precision::kInt8: return "int8";
  }
  return "?";
}

Precision ParsePrecision(const std::string& name) {
  if (name == "fp32") return Precision::kFloat32;
  if (name == "bf16") return Precision::kBFloat16;
  if (name == "int8") return Precision::kInt8;
  throw ConfigError("precision '" + name + "': must be fp32, bf16 or int8");
}

Precision FloatPrecision(Precision precision) {
  if (precision != Precision::kInt8) return precision;
  return CpuHasBFloat16() ? Precision::kBFloat16 : Precision::kFloat32;
}

Precision PrecisionThisCpuRuns(Precision requested, std::string* notice) {
  if (requested == Precision::kBFloat16 && !CpuHasBFloat16()) {
    if (notice) *notice = "this CPU has no bfloat16 units (emulated bf16 is 50-100x slower): running fp32 instead";
    return Precision::kFloat32;
  }
  if (requested == Precision::kInt8 && !CpuHasInt8DotProducts() && notice)
    *notice = "this CPU has no int8 dot products (VNNI; int8 there is approximate and no faster): the calibrated "
              "layers run in " + ToString(FloatPrecision(requested)) + " instead";
  return requested;
}

bool CpuHasBFloat16() { return ActiveIsa() == Isa::kAvx512 && CpuHasBFloat16Units(); }

bool CpuHasInt8DotProducts() { return ActiveIsa() == Isa::kAvx512 && CpuHasInt8DotProductUnits(); }

}  // namespace agronav
