#include "surf/nn/precision.h"

#include <oneapi/dnnl/dnnl.hpp>

#include "surf/common/check.h"
#include "surf/common/enum_names.h"

namespace surf::nn {

namespace {
constexpr EnumTable<Precision, 3> kPrecisions = {
    {{Precision::kAuto, "auto"}, {Precision::kFp32, "fp32"}, {Precision::kBf16, "bf16"}}};
}  // namespace

Precision parse_precision(const std::string& text) { return parse_enum(kPrecisions, text, "precision"); }
std::string to_string(Precision precision) { return enum_name(kPrecisions, precision); }

bool cpu_supports_bf16() {
  // oneDNN's own ISA detection: avx512_core_bf16 covers AVX512-BF16; AMX implies it on the CPUs that have it.
  static const bool supported = [] {
    const dnnl::cpu_isa isa = dnnl::get_effective_cpu_isa();
    switch (isa) {
      case dnnl::cpu_isa::avx512_core_bf16:
      case dnnl::cpu_isa::avx512_core_amx:
        return true;
      default:
        return false;
    }
  }();
  return supported;
}

Precision resolve(Precision precision) {
  if (precision == Precision::kAuto) return cpu_supports_bf16() ? Precision::kBf16 : Precision::kFp32;
  if (precision == Precision::kBf16) {
    require(cpu_supports_bf16(),
            "precision bf16 requested but this CPU has neither avx512_bf16 nor amx_bf16");
  }
  return precision;
}

}  // namespace surf::nn
