// What the machine's two CPUs share: one kernel at a time, run alone and then as two copies at
// once (bench/cores.sh pins each copy to its own CPU). A kernel that runs as fast beside its twin
// as alone does not share the resource it is bound by; one that runs at half speed does.
//   fma      eight independent FMA chains on 4-wide vectors: the core's floating-point ports
//   chain    one dependent chain of divides and square roots: latency, no port pressure
//   l2       sweeps over a 512 KiB array (private L2 on most cores)
//   l3       sweeps over an 8 MiB array (shared L3 on most)
//   dram     sweeps over a 512 MiB array: memory bandwidth
//   rows     the first half step of 10 000 balls (Scree's integrate_positions: eight 3-vectors
//            and two scalars per row read, three written, ~2 MB), 20 000 times; with
//            OMP_NUM_THREADS=2 the two threads take half the rows each, as Scree's threads do
//   pingpong two threads hand one cache line back and forth (needs OMP_NUM_THREADS=2): the time
//            one core takes to see a line the other wrote, printed in ns per hand-over
// Prints "kernel seconds checksum"; the checksum keeps the compiler from dropping the work.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <omp.h>
#include <vector>

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double fma_kernel(long n) {
  // 8 chains x 4 lanes, written as plain arrays the compiler vectorises
  double a[8][4], b[4] = {1.0000001, 0.9999999, 1.0000002, 0.9999998}, c[4] = {1e-9, -1e-9, 2e-9, -2e-9};
  for (int k = 0; k < 8; ++k)
    for (int l = 0; l < 4; ++l) a[k][l] = 1.0 + 0.01 * k + 0.001 * l;
  for (long i = 0; i < n; ++i)
    for (int k = 0; k < 8; ++k)
      for (int l = 0; l < 4; ++l) a[k][l] = a[k][l] * b[l] + c[l];
  double s = 0;
  for (int k = 0; k < 8; ++k)
    for (int l = 0; l < 4; ++l) s += a[k][l];
  return s;
}

double chain_kernel(long n) {
  double x = 1.5;
  for (long i = 0; i < n; ++i) x = std::sqrt(x + 2.0) / (x + 0.5) + 1.0;
  return x;
}

double sweep_kernel(std::size_t bytes, long passes) {
  // integer sums: their order does not matter, so the compiler makes them vector loads and adds
  std::vector<std::uint64_t> v(bytes / sizeof(std::uint64_t), 1);
  std::uint64_t s = 0;
  for (long p = 0; p < passes; ++p) {
    for (std::size_t i = 0; i < v.size(); ++i) s += v[i];
    v[static_cast<std::size_t>(p) % v.size()] += 1;
  }
  return static_cast<double>(s);
}

double rows_kernel(std::size_t n, long passes) {
  struct V {
    double x, y, z;
  };
  std::vector<V> pos(n, {1, 2, 3}), pos0(n, {1, 2, 3}), vel(n, {0, 0, 0}), spin(n, {0, 0, 0}), force(n, {0, 0, 1}), torque(n, {0, 0, 1});
  std::vector<double> im(n, 1.0), ii(n, 1.0);
  const double h = 1e-7, dt = 2e-7;
  double s = 0;
  for (long p = 0; p < passes; ++p) {
    double mx = 0;
#pragma omp parallel for schedule(static) reduction(max : mx)
    for (std::size_t i = 0; i < n; ++i) {
      vel[i] = {vel[i].x + h * im[i] * force[i].x, vel[i].y + h * im[i] * force[i].y, vel[i].z + h * im[i] * force[i].z};
      spin[i] = {spin[i].x + h * ii[i] * torque[i].x, spin[i].y + h * ii[i] * torque[i].y, spin[i].z + h * ii[i] * torque[i].z};
      pos[i] = {pos[i].x + dt * vel[i].x, pos[i].y + dt * vel[i].y, pos[i].z + dt * vel[i].z};
      const double dx = pos[i].x - pos0[i].x, dy = pos[i].y - pos0[i].y, dz = pos[i].z - pos0[i].z;
      mx = std::max(mx, dx * dx + dy * dy + dz * dz);
    }
    s += mx;
  }
  return s;
}

double pingpong_kernel(long n) {
  // an atomic counter each thread bumps when it sees the other's last value
  alignas(64) static std::atomic<long> flag{0};
  double ns = 0;
#pragma omp parallel num_threads(2)
  {
    const long me = omp_get_thread_num();
    if (omp_get_num_threads() == 2) {
#pragma omp barrier
      const double t0 = now();
      for (long i = me; i < n; i += 2) {
        while (flag.load(std::memory_order_acquire) != i) {
        }
        flag.store(i + 1, std::memory_order_release);
      }
      if (me == 0) ns = (now() - t0) / static_cast<double>(n) * 1e9;
    }
  }
  return ns;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: cores fma|chain|l2|l3|dram|rows|pingpong\n");
    return 2;
  }
  const char* k = argv[1];
  const double t0 = now();
  double s = 0;
  if (!std::strcmp(k, "fma"))
    s = fma_kernel(400'000'000L);
  else if (!std::strcmp(k, "chain"))
    s = chain_kernel(60'000'000L);
  else if (!std::strcmp(k, "l2"))
    s = sweep_kernel(512u << 10, 40'000L);
  else if (!std::strcmp(k, "l3"))
    s = sweep_kernel(8u << 20, 2'500L);
  else if (!std::strcmp(k, "dram"))
    s = sweep_kernel(512u << 20, 40L);
  else if (!std::strcmp(k, "pingpong"))
    s = pingpong_kernel(2'000'000L);
  else if (!std::strcmp(k, "rows"))
    s = rows_kernel(10'000, 20'000L);
  else {
    std::fprintf(stderr, "cores: unknown kernel '%s'\n", k);
    return 2;
  }
  std::printf("%s %.3f %.6g %d\n", k, now() - t0, s, omp_get_max_threads());
  return 0;
}
