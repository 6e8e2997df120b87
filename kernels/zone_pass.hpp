#pragma once
/// @file zone_pass.hpp
/// The zone pass of the mechanical cycle: for every zone of a range of grains, the strain and spin
/// increments, the objective stress update and the corner forces (the arithmetic of
/// tetrahedron.hpp's zone_update, written out in scalars), summed into the grid points of those
/// grains.
///
/// EQUATIONS (see tetrahedron.hpp): with d_l = du_l - du_0, e_l = p_l - p_0 at the end of the step,
/// m_l = e_l - d_l / 2 at mid-step, a_l the doubled area vectors (a1 = e3 x e2, a2 = e1 x e3,
/// a3 = e2 x e1) and b_l the same at mid-step:
///   V = -e1 . a1 / 6, V_mid = -m1 . b1 / 6;
///   L = -(1 / (6 V_mid)) sum_{l=1..3} d_l b_l^T (strain from mid-step gradients);
///   s <- s + w s - s w + 2 G de + (K - 2 G / 3) tr(de) I, w = (L - L^T) / 2, de = (L + L^T) / 2;
///   f_l = s a_l / 6 for l = 1..3 (forces from end-of-step gradients), f_0 = -(f_1 + f_2 + f_3).
/// A zone whose volume at either configuration is not positive, or below
/// degenerate_volume_ratio x (longest edge from node 0)^3, keeps its stress, gets status inverted
/// and contributes no force.
///
/// UNITS: m, Pa, N. Stress tension-positive.
///
/// DATA LAYOUT ASSUMPTIONS
/// - Zones of a grain are contiguous, and so are its grid points (grain_zone_offsets,
///   grain_point_offsets, CSR); a zone's four grid points belong to its own grain. So a range of
///   grains writes only its own grid points: disjoint ranges of grains may run concurrently.
/// - Moduli are per grain (bulk, shear), looked up through the zone's grain.
/// - Grid-point columns x, y, z are the positions after this step's increment dux, duy, duz (v dt);
///   the positions before it were x - dux.
///
/// READS x, y, z, dux, duy, duz, n0..n3, zone_grain, bulk, shear, grain offsets;
/// READS AND WRITES the six stress columns of the range's zones;
/// WRITES status of the range's zones, and fx, fy, fz (and, when Measure, applied) of the range's
/// grid points: fx = sum over the grain's zones, ascending, of corners 0..3 of the force on that
/// corner; applied = the same sum of the corner forces' magnitudes (the zone part of the "applied"
/// force of the paper's Eq. 9).
///
/// Zones go in chunks of up to zone_chunk, in three steps:
/// 1. stage_corners reads the chunk's corner positions and increments, and its moduli, into a local
///    block. Under AVX-512 it takes the zones grain by grain: a grain of at most permute_points
///    grid points (contiguous) has each coordinate in two or four vector registers, and every
///    corner of eight zones is picked from them by permutes. Larger grains, and builds without
///    AVX-512, gather by index into the same block (CornerStaging).
/// 2. A loop without branches over the block's contiguous doubles computes the stresses and the
///    corner forces; the compiler vectorises it across zones (no gathers, no 32-bit lanes).
/// 3. The corner forces are added to the grid points in zone order.
/// The arithmetic is the same operation sequence in every lane, and the build does not contract
/// multiplications and additions (-ffp-contract=off), so vectorised, scalar, differently-blocked
/// and differently-staged runs agree to the bit.
/// No allocation, no I/O, no exceptions, no globals.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

// Whether the build can pick corners by permutes (AVX-512 F and VL): the one place that asks.
#if defined(__AVX512F__) && defined(__AVX512VL__)
#define GBM_ZONE_PASS_PERMUTES 1
#include <immintrin.h>
#else
#define GBM_ZONE_PASS_PERMUTES 0
#endif

#include "kernels/tetrahedron.hpp"
#include "kernels/traffic.hpp"

namespace gbm::kernels {

/// Zones per chunk of the vectorised loop (the corner buffer holds 13 x zone_chunk doubles).
inline constexpr std::size_t zone_chunk = 64;

/// Structure-of-arrays view for zone_pass (see DATA LAYOUT ASSUMPTIONS above).
struct ZonePassView {
  // Grid points, indexed by grid-point id
  std::span<const double> x, y, z;        ///< current positions (m)
  std::span<const double> dux, duy, duz;  ///< displacement increments of this step, v dt (m)
  // Zones, indexed by zone id
  std::span<const std::uint32_t> n0, n1, n2, n3;   ///< grid points, positive orientation
  std::span<const std::uint32_t> zone_grain;       ///< grain of each zone
  std::span<double> sxx, syy, szz, sxy, syz, szx;  ///< stress (Pa), tension-positive; in/out
  std::span<std::uint8_t> status;                  ///< ZoneStatus per zone; out
  // Grains, indexed by grain id
  std::span<const std::uint32_t> grain_zone_offsets;   ///< size grains + 1
  std::span<const std::uint32_t> grain_point_offsets;  ///< size grains + 1
  std::span<const double> bulk, shear;                 ///< moduli K, G (Pa)
  // Out, indexed by grid-point id
  std::span<double> fx, fy, fz;  ///< sum of the corner forces on each grid point (N)
  std::span<double> applied;     ///< sum of their magnitudes (N); written when Measure
};

/// One zone: the new stress and the four corner forces from the node positions after the step
/// (p) and the increments over it (du). Branch-free, so it vectorises inside a loop.
/// @param[in] p node positions, p[l][i] = coordinate i of node l (m)
/// @param[in] du node increments over the step (m)
/// @param[in] bulk bulk modulus K (Pa)
/// @param[in] shear shear modulus G (Pa)
/// @param[in,out] s stress xx, yy, zz, xy, yz, zx (Pa); unchanged when the zone is inverted
/// @param[out] f force on node l, f[l][i] (N); zero when the zone is inverted
/// @return true when updated, false for an inverted or degenerate zone
inline bool zone_item(const double (&p)[4][3], const double (&du)[4][3], double bulk, double shear,
                      double (&s)[6], double (&f)[4][3]) noexcept {
  // Increments relative to node 0, and edges from node 0 at the end of the step.
  const double u0x = du[0][0], u0y = du[0][1], u0z = du[0][2];
  const double d1x = du[1][0] - u0x, d1y = du[1][1] - u0y, d1z = du[1][2] - u0z;
  const double d2x = du[2][0] - u0x, d2y = du[2][1] - u0y, d2z = du[2][2] - u0z;
  const double d3x = du[3][0] - u0x, d3y = du[3][1] - u0y, d3z = du[3][2] - u0z;
  const double p0x = p[0][0], p0y = p[0][1], p0z = p[0][2];
  const double e1x = p[1][0] - p0x, e1y = p[1][1] - p0y, e1z = p[1][2] - p0z;
  const double e2x = p[2][0] - p0x, e2y = p[2][1] - p0y, e2z = p[2][2] - p0z;
  const double e3x = p[3][0] - p0x, e3y = p[3][1] - p0y, e3z = p[3][2] - p0z;
  // Mid-step edges: e - d / 2.
  const double m1x = e1x - 0.5 * d1x, m1y = e1y - 0.5 * d1y, m1z = e1z - 0.5 * d1z;
  const double m2x = e2x - 0.5 * d2x, m2y = e2y - 0.5 * d2y, m2z = e2z - 0.5 * d2z;
  const double m3x = e3x - 0.5 * d3x, m3y = e3y - 0.5 * d3y, m3z = e3z - 0.5 * d3z;
  // Doubled area vectors a1 = e3 x e2, a2 = e1 x e3, a3 = e2 x e1 (end and mid).
  const double a1x = e3y * e2z - e3z * e2y, a1y = e3z * e2x - e3x * e2z,
               a1z = e3x * e2y - e3y * e2x;
  const double a2x = e1y * e3z - e1z * e3y, a2y = e1z * e3x - e1x * e3z,
               a2z = e1x * e3y - e1y * e3x;
  const double a3x = e2y * e1z - e2z * e1y, a3y = e2z * e1x - e2x * e1z,
               a3z = e2x * e1y - e2y * e1x;
  const double b1x = m3y * m2z - m3z * m2y, b1y = m3z * m2x - m3x * m2z,
               b1z = m3x * m2y - m3y * m2x;
  const double b2x = m1y * m3z - m1z * m3y, b2y = m1z * m3x - m1x * m3z,
               b2z = m1x * m3y - m1y * m3x;
  const double b3x = m2y * m1z - m2z * m1y, b3y = m2z * m1x - m2x * m1z,
               b3z = m2x * m1y - m2y * m1x;
  const double volume = -(e1x * a1x + e1y * a1y + e1z * a1z) / 6.0;
  const double volume_mid = -(m1x * b1x + m1y * b1y + m1z * b1z) / 6.0;
  // The degenerate rule of tet_gradients, at both configurations.
  auto max3 = [](double a, double b, double c) { return std::max(std::max(a, b), c); };
  const double edge2 = max3(e1x * e1x + e1y * e1y + e1z * e1z, e2x * e2x + e2y * e2y + e2z * e2z,
                            e3x * e3x + e3y * e3y + e3z * e3z);
  const double edge2_mid =
      max3(m1x * m1x + m1y * m1y + m1z * m1z, m2x * m2x + m2y * m2y + m2z * m2z,
           m3x * m3x + m3y * m3y + m3z * m3z);
  constexpr double r2 = degenerate_volume_ratio * degenerate_volume_ratio;
  // Non-short-circuit & keeps the function free of branches.
  const bool ok = (volume > 0.0) & (volume * volume > r2 * edge2 * edge2 * edge2) &
                  (volume_mid > 0.0) &
                  (volume_mid * volume_mid > r2 * edge2_mid * edge2_mid * edge2_mid);
  // L_ij = scale sum_l d_l,i b_l,j with scale = -1 / (6 V_mid). (For an inverted zone V_mid may be
  // 0 and the values below meaningless; they are discarded by the selects at the end.)
  const double scale = -1.0 / (6.0 * volume_mid);
  const double lxx = scale * (d1x * b1x + d2x * b2x + d3x * b3x);
  const double lxy = scale * (d1x * b1y + d2x * b2y + d3x * b3y);
  const double lxz = scale * (d1x * b1z + d2x * b2z + d3x * b3z);
  const double lyx = scale * (d1y * b1x + d2y * b2x + d3y * b3x);
  const double lyy = scale * (d1y * b1y + d2y * b2y + d3y * b3y);
  const double lyz = scale * (d1y * b1z + d2y * b2z + d3y * b3z);
  const double lzx = scale * (d1z * b1x + d2z * b2x + d3z * b3x);
  const double lzy = scale * (d1z * b1y + d2z * b2y + d3z * b3y);
  const double lzz = scale * (d1z * b1z + d2z * b2z + d3z * b3z);
  // Spin w = (L - L^T) / 2: w_xy = -w_yx etc.
  const double wxy = 0.5 * (lxy - lyx), wyz = 0.5 * (lyz - lzy), wzx = 0.5 * (lzx - lxz);
  const double sxx = s[0], syy = s[1], szz = s[2];
  const double sxy = s[3], syz = s[4], szx = s[5];
  // Rotation s + w s - s w = s + r + r^T with r = w s (w antisymmetric, s symmetric):
  // r_ij = sum_k w_ik s_kj, with w_xx = 0, w_xy, w_xz = -w_zx, w_yx = -w_xy, w_yz, w_zx,
  // w_zy = -w_yz.
  const double rxx = wxy * sxy - wzx * szx;
  const double ryy = -wxy * sxy + wyz * syz;
  const double rzz = wzx * szx - wyz * syz;
  const double rxy = wxy * syy - wzx * syz;   // r_xy = w_xy s_yy + w_xz s_zy
  const double ryx = -wxy * sxx + wyz * szx;  // r_yx = w_yx s_xx + w_yz s_zx
  const double ryz = -wxy * szx + wyz * szz;  // r_yz = w_yx s_xz + w_yz s_zz
  const double rzy = wzx * sxy - wyz * syy;   // r_zy = w_zx s_xy + w_zy s_yy
  const double rzx = wzx * sxx - wyz * sxy;   // r_zx = w_zx s_xx + w_zy s_yx
  const double rxz = wxy * syz - wzx * szz;   // r_xz = w_xy s_yz + w_xz s_zz
  const double g = shear;
  const double lame = bulk - 2.0 * g / 3.0;
  const double trace = lxx + lyy + lzz;
  const double nxx = sxx + 2.0 * rxx + 2.0 * g * lxx + lame * trace;
  const double nyy = syy + 2.0 * ryy + 2.0 * g * lyy + lame * trace;
  const double nzz = szz + 2.0 * rzz + 2.0 * g * lzz + lame * trace;
  const double nxy = sxy + (rxy + ryx) + g * (lxy + lyx);
  const double nyz = syz + (ryz + rzy) + g * (lyz + lzy);
  const double nzx = szx + (rzx + rxz) + g * (lzx + lxz);
  // f_l = s a_l / 6 at the end of the step.
  constexpr double sixth = 1.0 / 6.0;
  const double f1x = sixth * (nxx * a1x + nxy * a1y + nzx * a1z);
  const double f1y = sixth * (nxy * a1x + nyy * a1y + nyz * a1z);
  const double f1z = sixth * (nzx * a1x + nyz * a1y + nzz * a1z);
  const double f2x = sixth * (nxx * a2x + nxy * a2y + nzx * a2z);
  const double f2y = sixth * (nxy * a2x + nyy * a2y + nyz * a2z);
  const double f2z = sixth * (nzx * a2x + nyz * a2y + nzz * a2z);
  const double f3x = sixth * (nxx * a3x + nxy * a3y + nzx * a3z);
  const double f3y = sixth * (nxy * a3x + nyy * a3y + nyz * a3z);
  const double f3z = sixth * (nzx * a3x + nyz * a3y + nzz * a3z);
  s[0] = ok ? nxx : sxx;
  s[1] = ok ? nyy : syy;
  s[2] = ok ? nzz : szz;
  s[3] = ok ? nxy : sxy;
  s[4] = ok ? nyz : syz;
  s[5] = ok ? nzx : szx;
  f[0][0] = ok ? -(f1x + f2x + f3x) : 0.0;
  f[0][1] = ok ? -(f1y + f2y + f3y) : 0.0;
  f[0][2] = ok ? -(f1z + f2z + f3z) : 0.0;
  f[1][0] = ok ? f1x : 0.0;
  f[1][1] = ok ? f1y : 0.0;
  f[1][2] = ok ? f1z : 0.0;
  f[2][0] = ok ? f2x : 0.0;
  f[2][1] = ok ? f2y : 0.0;
  f[2][2] = ok ? f2z : 0.0;
  f[3][0] = ok ? f3x : 0.0;
  f[3][1] = ok ? f3y : 0.0;
  f[3][2] = ok ? f3z : 0.0;
  return ok;
}

/// How zone_pass reads its zones' corners into the chunk's staging block (the same values, so
/// the same bits, either way).
enum class CornerStaging {
  gather,   ///< one load a corner coordinate by grid-point index, element by element
  permute,  ///< a grain's grid points held in vector registers and picked by permutes (AVX-512;
            ///< grains of more than permute_points points, and builds without AVX-512, gather)
  best      ///< permute where the build has AVX-512, else gather
};

/// The most grid points a grain may have for its corners to be picked by permutes: four 512-bit
/// registers a coordinate.
inline constexpr std::size_t permute_points = 32;

/// Whether this build can pick corners by permutes (AVX-512 F and VL).
inline constexpr bool permute_staging_available = GBM_ZONE_PASS_PERMUTES == 1;

/// Fills pc[l][k][i] with coordinate k (x, y, z, dux, duy, duz) of corner l of zone chunk + i, and
/// moduli[0][i], moduli[1][i] with the bulk and shear moduli of its grain, for i < n: the chunk's
/// corners, read once, for the arithmetic loop to read contiguously.
template <CornerStaging Staging>
inline void stage_corners(const ZonePassView& v, std::size_t chunk, std::size_t n,
                          double (&pc)[4][6][zone_chunk],
                          double (&moduli)[2][zone_chunk]) noexcept {
  const double* const __restrict col[6] = {v.x.data(),   v.y.data(),   v.z.data(),
                                           v.dux.data(), v.duy.data(), v.duz.data()};
  const std::uint32_t* const __restrict node[4] = {v.n0.data(), v.n1.data(), v.n2.data(),
                                                   v.n3.data()};
  auto gather = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      for (int l = 0; l < 4; ++l) {
        const std::uint32_t q = node[l][chunk + i];
        for (int k = 0; k < 6; ++k) pc[l][k][i] = col[k][q];
      }
      const std::uint32_t grain = v.zone_grain[chunk + i];
      moduli[0][i] = v.bulk[grain];
      moduli[1][i] = v.shear[grain];
    }
  };
#if GBM_ZONE_PASS_PERMUTES
  if constexpr (Staging != CornerStaging::gather) {
    // Grain by grain: the grain's points (contiguous) in two or four registers a coordinate, each
    // corner of eight zones picked from them by one two-register permute (up to 16 points) or two
    // and a blend (up to 32).
    std::size_t i = 0;
    while (i < n) {
      const std::uint32_t grain = v.zone_grain[chunk + i];
      const std::size_t end = std::min<std::size_t>(n, v.grain_zone_offsets[grain + 1] - chunk);
      const std::uint32_t base = v.grain_point_offsets[grain];
      const std::size_t points = v.grain_point_offsets[grain + 1] - base;
      if (points > permute_points) {
        gather(i, end);
        i = end;
        continue;
      }
      const __m512d bulk = _mm512_set1_pd(v.bulk[grain]);
      const __m512d shear = _mm512_set1_pd(v.shear[grain]);
      const __m512i base_v = _mm512_set1_epi64(base);
      const __m512i sixteen = _mm512_set1_epi64(16);
      // Masks of the grain's points in each register (masked loads read nothing past them), and
      // each register's offset into the grain (0 for a register it does not fill, so that no
      // pointer is formed past the columns' end).
      __mmask8 load_mask[4];
      std::size_t offset[4];
      for (int r = 0; r < 4; ++r) {
        const std::size_t first = 8 * static_cast<std::size_t>(r);
        const std::size_t count = points > first ? std::min<std::size_t>(8, points - first) : 0;
        load_mask[r] = static_cast<__mmask8>((1u << count) - 1u);
        offset[r] = count > 0 ? first : 0;
      }
      for (std::size_t group = i; group < end; group += 8) {
        const std::size_t lanes = std::min<std::size_t>(8, end - group);
        const auto lane_mask = static_cast<__mmask8>((1u << lanes) - 1u);
        _mm512_mask_storeu_pd(moduli[0] + group, lane_mask, bulk);
        _mm512_mask_storeu_pd(moduli[1] + group, lane_mask, shear);
        __m512i idx[4];
        __mmask8 high[4];
        for (int l = 0; l < 4; ++l) {
          const __m256i q = _mm256_maskz_loadu_epi32(lane_mask, node[l] + chunk + group);
          idx[l] = _mm512_sub_epi64(_mm512_cvtepu32_epi64(q), base_v);
          high[l] = _mm512_test_epi64_mask(idx[l], sixteen);
        }
        if (points <= 16) {
          for (int k = 0; k < 6; ++k) {
            const double* g = col[k] + base;
            const __m512d r0 = _mm512_maskz_loadu_pd(load_mask[0], g);
            const __m512d r1 = _mm512_maskz_loadu_pd(load_mask[1], g + offset[1]);
            for (int l = 0; l < 4; ++l)
              _mm512_mask_storeu_pd(pc[l][k] + group, lane_mask,
                                    _mm512_permutex2var_pd(r0, idx[l], r1));
          }
          continue;
        }
        for (int k = 0; k < 6; ++k) {
          const double* g = col[k] + base;
          const __m512d r0 = _mm512_maskz_loadu_pd(load_mask[0], g);
          const __m512d r1 = _mm512_maskz_loadu_pd(load_mask[1], g + offset[1]);
          const __m512d r2 = _mm512_maskz_loadu_pd(load_mask[2], g + offset[2]);
          const __m512d r3 = _mm512_maskz_loadu_pd(load_mask[3], g + offset[3]);
          for (int l = 0; l < 4; ++l) {
            const __m512d low = _mm512_permutex2var_pd(r0, idx[l], r1);
            const __m512d upper = _mm512_permutex2var_pd(r2, idx[l], r3);
            _mm512_mask_storeu_pd(pc[l][k] + group, lane_mask,
                                  _mm512_mask_blend_pd(high[l], low, upper));
          }
        }
      }
      i = end;
    }
    return;
  }
#endif
  gather(0, n);
}

/// Zone pass over the grains [grain_begin, grain_end): updates the stress and status of their
/// zones and writes fx, fy, fz (and applied, when Measure) of their grid points.
/// @return true when some zone of the range is inverted or degenerate
template <bool Measure, CornerStaging Staging = CornerStaging::best>
inline bool zone_pass(const ZonePassView& v, std::size_t grain_begin,
                      std::size_t grain_end) noexcept {
  const std::size_t point_begin = v.grain_point_offsets[grain_begin];
  const std::size_t point_end = v.grain_point_offsets[grain_end];
  for (std::size_t p = point_begin; p < point_end; ++p) {
    v.fx[p] = 0.0;
    v.fy[p] = 0.0;
    v.fz[p] = 0.0;
    if constexpr (Measure) v.applied[p] = 0.0;
  }
  const std::size_t zone_begin = v.grain_zone_offsets[grain_begin];
  const std::size_t zone_end = v.grain_zone_offsets[grain_end];
  // Raw pointers: the vectoriser sees through them more reliably than through spans.
  const std::uint32_t* __restrict n0 = v.n0.data();
  const std::uint32_t* __restrict n1 = v.n1.data();
  const std::uint32_t* __restrict n2 = v.n2.data();
  const std::uint32_t* __restrict n3 = v.n3.data();
  double* __restrict sxx = v.sxx.data();
  double* __restrict syy = v.syy.data();
  double* __restrict szz = v.szz.data();
  double* __restrict sxy = v.sxy.data();
  double* __restrict syz = v.syz.data();
  double* __restrict szx = v.szx.data();
  double* __restrict fx = v.fx.data();
  double* __restrict fy = v.fy.data();
  double* __restrict fz = v.fz.data();
  double* __restrict applied = v.applied.data();
  alignas(64) double pc[4][6][zone_chunk];
  alignas(64) double moduli[2][zone_chunk];
  alignas(64) double cf[4][3][zone_chunk];
  alignas(64) double norm[4][zone_chunk];
  alignas(64) double good[zone_chunk];
  bool bad = false;
  for (std::size_t chunk = zone_begin; chunk < zone_end; chunk += zone_chunk) {
    const std::size_t n = std::min(zone_chunk, zone_end - chunk);
    stage_corners<Staging>(v, chunk, n, pc, moduli);
#pragma GCC ivdep
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t zone = chunk + i;
      const double p[4][3] = {{pc[0][0][i], pc[0][1][i], pc[0][2][i]},
                              {pc[1][0][i], pc[1][1][i], pc[1][2][i]},
                              {pc[2][0][i], pc[2][1][i], pc[2][2][i]},
                              {pc[3][0][i], pc[3][1][i], pc[3][2][i]}};
      const double du[4][3] = {{pc[0][3][i], pc[0][4][i], pc[0][5][i]},
                               {pc[1][3][i], pc[1][4][i], pc[1][5][i]},
                               {pc[2][3][i], pc[2][4][i], pc[2][5][i]},
                               {pc[3][3][i], pc[3][4][i], pc[3][5][i]}};
      double s[6] = {sxx[zone], syy[zone], szz[zone], sxy[zone], syz[zone], szx[zone]};
      double f[4][3];
      const bool ok = zone_item(p, du, moduli[0][i], moduli[1][i], s, f);
      sxx[zone] = s[0];
      syy[zone] = s[1];
      szz[zone] = s[2];
      sxy[zone] = s[3];
      syz[zone] = s[4];
      szx[zone] = s[5];
      good[i] = ok ? 1.0 : 0.0;
      cf[0][0][i] = f[0][0];
      cf[0][1][i] = f[0][1];
      cf[0][2][i] = f[0][2];
      cf[1][0][i] = f[1][0];
      cf[1][1][i] = f[1][1];
      cf[1][2][i] = f[1][2];
      cf[2][0][i] = f[2][0];
      cf[2][1][i] = f[2][1];
      cf[2][2][i] = f[2][2];
      cf[3][0][i] = f[3][0];
      cf[3][1][i] = f[3][1];
      cf[3][2][i] = f[3][2];
      if constexpr (Measure) {
        norm[0][i] = std::sqrt(f[0][0] * f[0][0] + f[0][1] * f[0][1] + f[0][2] * f[0][2]);
        norm[1][i] = std::sqrt(f[1][0] * f[1][0] + f[1][1] * f[1][1] + f[1][2] * f[1][2]);
        norm[2][i] = std::sqrt(f[2][0] * f[2][0] + f[2][1] * f[2][1] + f[2][2] * f[2][2]);
        norm[3][i] = std::sqrt(f[3][0] * f[3][0] + f[3][1] * f[3][1] + f[3][2] * f[3][2]);
      }
    }
    // Into the grid points, in zone order (the order of a gather over ascending corners).
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t zone = chunk + i;
      const bool ok = good[i] != 0.0;
      v.status[zone] = static_cast<std::uint8_t>(ok ? ZoneStatus::ok : ZoneStatus::inverted);
      bad |= !ok;
      const std::uint32_t q[4] = {n0[zone], n1[zone], n2[zone], n3[zone]};
      for (int l = 0; l < 4; ++l) {
        fx[q[l]] += cf[l][0][i];
        fy[q[l]] += cf[l][1][i];
        fz[q[l]] += cf[l][2][i];
        if constexpr (Measure) applied[q[l]] += norm[l][i];
      }
    }
  }
  return bad;
}

/// The columns zone_pass moves over all grains (Traffic), on a plain or a Measure cycle.
inline void count_traffic(const ZonePassView& v, bool measure, Traffic& t) {
  for (const auto& c : {v.x, v.y, v.z, v.dux, v.duy, v.duz}) t.read(c);
  for (const auto& c : {v.n0, v.n1, v.n2, v.n3, v.zone_grain}) t.read(c);
  for (const auto& c : {v.sxx, v.syy, v.szz, v.sxy, v.syz, v.szx}) t.update(c);
  t.write(v.status);
  t.read(v.grain_zone_offsets);
  t.read(v.grain_point_offsets);
  t.read(v.bulk);
  t.read(v.shear);
  for (const auto& c : {v.fx, v.fy, v.fz}) t.write(c);
  if (measure) t.write(v.applied);
}

}  // namespace gbm::kernels
