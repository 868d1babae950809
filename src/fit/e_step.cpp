#include "fit/e_step.hpp"
#include "fit/fast_exp.hpp"

#include <omp.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace kcgmm {

namespace {

// Flush-to-zero and denormals-are-zero while a chunk runs, restored after. A
// far component's responsibility is ~exp(−80) ≈ 1.8e−35, and its products with
// small offsets (a·dx·dy) are denormal floats, which cost ~100 cycles each on
// x86 (measured: 2× on the blob benchmark). Values below 1.2e−38 are zero for
// every statistic (float epsilon relative to sums ≥ 1).
class FlushDenormals {
 public:
  FlushDenormals() : csr_(_mm_getcsr()) { _mm_setcsr(csr_ | _MM_FLUSH_ZERO_ON | _MM_DENORMALS_ZERO_ON); }
  ~FlushDenormals() { _mm_setcsr(csr_); }
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
  unsigned csr_;
};

constexpr std::size_t kBlock = 256;   // points per inner block (fits L1)
// Points per reduction unit (fixed order, so the sums do not depend on the
// thread count). 2048 (was 8192): a body hull at 2 cm holds 8 500-13 600
// points, which 8192 split into one full chunk and a small one, so the second
// thread had ~20 % of the work; five chunks share out better. Body tracking
// from the joints, process frames/s, same sitting: walk 377 -> 434, run 247
// -> 278, kick 461 -> 540 (docs/measurements.md, "E-step chunks").
constexpr std::size_t kChunk = 2048;

struct Partial {
  std::vector<double> N, s, S;  // K, 3K, 6K (S upper triangle xx xy xz yy yz zz)
  double log_likelihood = 0;
  double outlier_N = 0;  // Σ_n α_{n,0} of the outlier component
  explicit Partial(int K) : N(K, 0.0), s(3 * K, 0.0), S(6 * K, 0.0) {}
};

// A block's bounding box in the chunk's reference coordinates.
struct BlockBox {
  float x0, y0, z0, x1, y1, z1;
};

// The cull's margin: a component is left out of a block when its ln p lies
// more than this below another's at every point of the block, i.e. its
// responsibility is below e^−16 ≈ 1.1e−7 everywhere (under two ulps of the
// point's sum, which is ≥ 1, in float; its statistics get 0 for at most that
// per point). Against 25 (e^−25 ≈ 1.4e−11): 1–3 % faster per clip, the
// accuracy over four starts the same (docs/measurements.md, "Speed and the folded knee").
constexpr float kCull = 16.f;

// The range of ln p_i over a box, by the triangle inequality in the Mahalanobis
// norm ‖d‖ = √(dᵀ Σ⁻¹ d): with c the box centre minus μ_i and r the largest
// norm of a centre-to-corner offset (the norm is convex, so the corners bound
// the box), every point of the box has ‖c‖ − r ≤ ‖y − μ_i‖ ≤ ‖c‖ + r.
struct LogDensityRange {
  float lower, upper;
};

LogDensityRange log_density_range(const ComponentTerms& c, const BlockBox& b) {
  const float dx = 0.5f * (b.x0 + b.x1) - c.mx, dy = 0.5f * (b.y0 + b.y1) - c.my, dz = 0.5f * (b.z0 + b.z1) - c.mz;
  const float hx = 0.5f * (b.x1 - b.x0), hy = 0.5f * (b.y1 - b.y0), hz = 0.5f * (b.z1 - b.z0);
  const float centre = std::sqrt(std::max(0.f, c.p00 * dx * dx + c.p11 * dy * dy + c.p22 * dz * dz +
                                                   2.f * (c.p01 * dx * dy + c.p02 * dx * dz + c.p12 * dy * dz)));
  // Corner offsets (hx, ±hy, ±hz) up to sign: the cross terms' best signs.
  const float u = 2.f * c.p01 * hx * hy, v = 2.f * c.p02 * hx * hz, w = 2.f * c.p12 * hy * hz;
  const float cross = std::max({u + v + w, u - v - w, -u + v - w, -u - v + w});
  const float radius = std::sqrt(std::max(0.f, c.p00 * hx * hx + c.p11 * hy * hy + c.p22 * hz * hz + cross));
  const float near = std::max(0.f, centre - radius), far = centre + radius;
  return {c.log_norm - 0.5f * far * far, c.log_norm - 0.5f * near * near};
}

// One clone per instruction set (fast_exp.hpp): the library is built for
// x86-64-v2, and AVX2/AVX-512 widen every loop below 2–4×. The clone is chosen
// once per process, so results stay identical at any thread count.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void process_chunk(
    const PointSet& pts, std::size_t begin, std::size_t end, const Vec3& ref, const std::vector<ComponentTerms>& comp,
    float log_outlier, Partial& out) {
  // The outlier's term ln(w/V) is the same for every point: it starts each
  // point's max (−∞ when off, as without it) and adds one exp per point.
  const bool outlier = log_outlier > -std::numeric_limits<float>::infinity();
  const int K = static_cast<int>(comp.size());
  // Points per ln in the log-likelihood: K^group ≤ 2^960 (double's range is 2^1023).
  const std::size_t group =
      std::clamp<std::size_t>(960 / static_cast<std::size_t>(std::ceil(std::log2(K + 2.0))), 1, 64);
  alignas(64) float lx[kBlock], ly[kBlock], lz[kBlock], mx[kBlock], sum[kBlock];
  std::vector<float> logp(static_cast<std::size_t>(K) * kBlock);
  std::vector<int> active(static_cast<std::size_t>(K));
  std::vector<LogDensityRange> range(static_cast<std::size_t>(K));
  const float rx = static_cast<float>(ref.x()), ry = static_cast<float>(ref.y()), rz = static_cast<float>(ref.z());
  for (std::size_t b0 = begin; b0 < end; b0 += kBlock) {
    const std::size_t B = std::min(kBlock, end - b0);
    float x0 = std::numeric_limits<float>::max(), y0 = x0, z0 = x0, x1 = -x0, y1 = -x0, z1 = -x0;
#pragma omp simd reduction(min : x0, y0, z0) reduction(max : x1, y1, z1)
    for (std::size_t n = 0; n < B; ++n) {
      lx[n] = pts.x[b0 + n] - rx;
      ly[n] = pts.y[b0 + n] - ry;
      lz[n] = pts.z[b0 + n] - rz;
      mx[n] = log_outlier;
      sum[n] = 0.f;
      x0 = std::min(x0, lx[n]);
      y0 = std::min(y0, ly[n]);
      z0 = std::min(z0, lz[n]);
      x1 = std::max(x1, lx[n]);
      y1 = std::max(y1, ly[n]);
      z1 = std::max(z1, lz[n]);
    }
    // Components too far from the block to matter (log_density_range): one
    // whose ln p can nowhere in the block's box come within kCull of the best
    // component's lowest value there is left out of this block. With points in
    // Z-order (point_order.hpp) a block covers a small box.
    const BlockBox box{x0, y0, z0, x1, y1, z1};
    float best_lower = log_outlier;
    for (int i = 0; i < K; ++i) {
      range[i] = log_density_range(comp[i], box);
      best_lower = std::max(best_lower, range[i].lower);
    }
    int A = 0;
    for (int i = 0; i < K; ++i)
      if (range[i].upper >= best_lower - kCull) active[A++] = i;
    for (int a = 0; a < A; ++a) {
      const ComponentTerms& c = comp[active[a]];
      float* lp = &logp[static_cast<std::size_t>(a) * kBlock];
#pragma omp simd
      for (std::size_t n = 0; n < B; ++n) {
        const float dx = lx[n] - c.mx, dy = ly[n] - c.my, dz = lz[n] - c.mz;
        const float q = c.p00 * dx * dx + c.p11 * dy * dy + c.p22 * dz * dz +
                        2.f * (c.p01 * dx * dy + c.p02 * dx * dz + c.p12 * dy * dz);
        lp[n] = c.log_norm - 0.5f * q;
        mx[n] = std::max(mx[n], lp[n]);
      }
    }
    alignas(64) float outlier_p[kBlock];
    if (outlier) {
#pragma omp simd
      for (std::size_t n = 0; n < B; ++n) {
        outlier_p[n] = fast_exp(log_outlier - mx[n]);
        sum[n] = outlier_p[n];
      }
    }
    for (int a = 0; a < A; ++a) {
      float* lp = &logp[static_cast<std::size_t>(a) * kBlock];
#pragma omp simd
      for (std::size_t n = 0; n < B; ++n) {
        // fast_exp clamps at −80: such a responsibility is 0 for every statistic,
        // and 2ⁿ stays a normal float (no slow underflow path).
        lp[n] = fast_exp(lp[n] - mx[n]);
        sum[n] += lp[n];
      }
    }
    // Σ_n (max_n + ln sum_n) with one ln per group: every sum_n lies in [1, K + 1]
    // (its largest term is exp(0) = 1), so a product of `group` of them stays far
    // below the double range; one scalar ln per point took a third of the E-step.
    double ll = 0;
    for (std::size_t g = 0; g < B; g += group) {
      const std::size_t ge = std::min(B, g + group);
      double product = 1, max_sum = 0;
#pragma omp simd reduction(* : product) reduction(+ : max_sum)
      for (std::size_t n = g; n < ge; ++n) {
        product *= static_cast<double>(sum[n]);
        max_sum += static_cast<double>(mx[n]);
      }
      ll += max_sum + std::log(product);
    }
#pragma omp simd
    for (std::size_t n = 0; n < B; ++n) sum[n] = 1.f / sum[n];
    out.log_likelihood += ll;
    if (outlier) {
      float o = 0;
#pragma omp simd reduction(+ : o)
      for (std::size_t n = 0; n < B; ++n) o += outlier_p[n] * sum[n];
      out.outlier_N += o;
    }
    for (int a = 0; a < A; ++a) {
      // Statistics about the component's own mean (small numbers, accurate in float).
      const int i = active[a];
      const ComponentTerms& c = comp[i];
      const float* lp = &logp[static_cast<std::size_t>(a) * kBlock];
      float n0 = 0, sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
#pragma omp simd reduction(+ : n0, sx, sy, sz, xx, xy, xz, yy, yz, zz)
      for (std::size_t n = 0; n < B; ++n) {
        const float a = lp[n] * sum[n];
        const float dx = lx[n] - c.mx, dy = ly[n] - c.my, dz = lz[n] - c.mz;
        const float ax = a * dx, ay = a * dy, az = a * dz;
        n0 += a;
        sx += ax;
        sy += ay;
        sz += az;
        xx += ax * dx;
        xy += ax * dy;
        xz += ax * dz;
        yy += ay * dy;
        yz += ay * dz;
        zz += az * dz;
      }
      out.N[i] += n0;
      double* s = &out.s[3 * i];
      s[0] += sx;
      s[1] += sy;
      s[2] += sz;
      double* S = &out.S[6 * i];
      S[0] += xx;
      S[1] += xy;
      S[2] += xz;
      S[3] += yy;
      S[4] += yz;
      S[5] += zz;
    }
  }
}

// The chunks on `threads` threads (the caller's included), one chunk a task,
// in TBB's shared worker pool, limited by a task arena per calling thread and
// thread count. Not an OpenMP region: the E-step opens one per EM iteration,
// thousands a second, and libgomp's threads spin between regions (300 000
// spins by default). That is free alone, but when more kcgmm processes run
// than there are cores (GNU parallel, a Slurm node, ctest -j) each process's
// spinning threads hold the cores the others wait for: two `kcgmm track` of
// the walk on 2 cores took 37 s together against 0.78 s for one (docs/measurements.md,
// "Concurrent processes"). TBB's workers back off and sleep. The partials are
// reduced in chunk order after, whichever thread ran them.
template <class Chunk>
void parallel_chunks(std::size_t chunks, int threads, const Chunk& chunk) {
  thread_local std::unique_ptr<tbb::task_arena> arena;
  if (!arena || arena->max_concurrency() != threads) arena = std::make_unique<tbb::task_arena>(threads);
  arena->execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, chunks, 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
          for (std::size_t c = r.begin(); c != r.end(); ++c) chunk(c);
        },
        tbb::simple_partitioner());
  });
}

}  // namespace

std::vector<ComponentTerms> component_terms(const Model& model, const Pose& pose, const Vec3& ref, double log_inlier) {
  std::vector<ComponentTerms> comp(model.segments.size());
  for (int i = 0; i < model.num_segments(); ++i) {
    const auto& c = pose.components[i];
    const Mat3 P = precision(model.segments[i], c);
    const Vec3 m = c.mu - ref;
    const double log_det = log_det_covariance(model.segments[i]);
    comp[i] = {float(m.x()),   float(m.y()),
               float(m.z()),   float(P(0, 0)),
               float(P(0, 1)), float(P(0, 2)),
               float(P(1, 1)), float(P(1, 2)),
               float(P(2, 2)), float(std::log(std::max(c.pi, 1e-300)) + log_inlier - 0.5 * log_det)};
  }
  return comp;
}

SufficientStatistics e_step(const Model& model, const PointSet& points, const Pose& pose, int threads,
                            const OutlierComponent& outlier) {
  const int K = model.num_segments();
  SufficientStatistics result;
  result.components.resize(K);
  result.num_points = points.size();
  if (points.empty()) return result;

  // Reference point: the first point, so float coordinates stay small.
  const Vec3 ref(points.x[0], points.y[0], points.z[0]);
  const std::vector<ComponentTerms> comp = component_terms(model, pose, ref, outlier.log_inlier_weight());

  const std::size_t chunks = (points.size() + kChunk - 1) / kChunk;
  std::vector<Partial> partial(chunks, Partial(K));
  const int nthreads = threads > 0 ? threads : omp_get_max_threads();
  const auto chunk = [&](std::size_t c) {
    const std::size_t begin = c * kChunk, end = std::min(points.size(), begin + kChunk);
    const FlushDenormals flush;
    process_chunk(points, begin, end, ref, comp, static_cast<float>(outlier.log_density()), partial[c]);
  };
  if (nthreads <= 1 || chunks <= 1) {
    for (std::size_t c = 0; c < chunks; ++c) chunk(c);
  } else {
    parallel_chunks(chunks, nthreads, chunk);
  }

  // Fixed-order reduction, then undo the shift to each component's mean μ_i:
  // s = s' + N μ, S = S' + s' μᵀ + μ s'ᵀ + N μ μᵀ.
  Partial total(K);
  for (const Partial& p : partial) {
    total.log_likelihood += p.log_likelihood;
    total.outlier_N += p.outlier_N;
    for (int i = 0; i < K; ++i) total.N[i] += p.N[i];
    for (int i = 0; i < 3 * K; ++i) total.s[i] += p.s[i];
    for (int i = 0; i < 6 * K; ++i) total.S[i] += p.S[i];
  }
  result.log_likelihood = total.log_likelihood;
  result.outlier_N = total.outlier_N;
  for (int i = 0; i < K; ++i) {
    ComponentStatistics& st = result.components[i];
    st.N = total.N[i];
    const Vec3 sp(total.s[3 * i], total.s[3 * i + 1], total.s[3 * i + 2]);
    const double* S = &total.S[6 * i];
    Mat3 Sp;
    Sp << S[0], S[1], S[2], S[1], S[3], S[4], S[2], S[4], S[5];
    const Vec3 mu = ref + Vec3(comp[i].mx, comp[i].my, comp[i].mz).cast<double>();
    st.s = sp + st.N * mu;
    st.S = Sp + sp * mu.transpose() + mu * sp.transpose() + st.N * mu * mu.transpose();
  }
  return result;
}

}  // namespace kcgmm
