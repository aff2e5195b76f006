// Arithmetic precision of the matrix products: fp32 everywhere, or bf16 inputs with fp32 accumulation and
// fp32 master weights (CPUs with AVX512-BF16 or AMX). Elementwise work and optimiser state are always fp32.
#pragma once

#include <string>

namespace surf::nn {

enum class Precision { kAuto, kFp32, kBf16 };

// "auto" | "fp32" | "bf16" (case-sensitive); anything else throws std::invalid_argument.
Precision parse_precision(const std::string& text);
std::string to_string(Precision precision);

// True when this CPU executes bf16 dot products natively (avx512_bf16 or amx_bf16), as oneDNN sees it.
bool cpu_supports_bf16();

// kAuto -> kBf16 where the CPU supports it, else kFp32. kBf16 on a CPU without support throws (no silent
// emulation that would be many times slower). kFp32 stays kFp32.
Precision resolve(Precision precision);

}  // namespace surf::nn
