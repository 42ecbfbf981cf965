// A program built for -march=x86-64-v4 (AVX-512) with fedec's start-up CPU check linked
// in, as every fedec binary has it (cpu_check_probe_test.sh runs it). Its static
// initialiser is written so that the compiler vectorises it with AVX-512: on a CPU
// without, the program would die of SIGILL before main, were it not for the check.
#include <cstdio>
#include <vector>

namespace {

std::vector<float> Ramp() {
  std::vector<float> x(4096);
  for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(i) * 0.5f;
  return x;
}

const std::vector<float> kRamp = Ramp();

}  // namespace

int main() {
  float sum = 0;
  for (float f : kRamp) sum += f;
  std::printf("cpu_check_probe ran: %g\n", sum);
  return 0;
}
