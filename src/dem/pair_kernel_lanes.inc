// The vector contact kernel, included by pair_kernel.cpp once per instruction set with
// LIQUEFY_LANES (doubles per register) and LIQUEFY_LANES_NS defined and the matching
// `#pragma GCC target` active. Every expression mirrors contact_pair() / spring_force() /
// rotate_into_tangent_plane() term by term and in the same association (a b + c as
// (a b) + c, -k xi as (-k) xi, ...): that, not just the formulas, is what makes each lane
// bitwise equal to the scalar kernel. Branches become selects; both sides are computed and
// the side not taken is discarded, so a division by zero there is harmless (no traps).
namespace LIQUEFY_LANES_NS {

constexpr int W = LIQUEFY_LANES;
typedef double vd __attribute__((vector_size(8 * W)));
typedef long long vm __attribute__((vector_size(8 * W)));

inline vd vsqrt(vd x) {
#if LIQUEFY_LANES == 4
  return _mm256_sqrt_pd(x);
#else
  // The masked form with all lanes set: GCC 12 warns that _mm512_sqrt_pd's undefined
  // pass-through operand is used uninitialized.
  return _mm512_mask_sqrt_pd(x, 0xff, x);
#endif
}
// Whether every lane of a comparison result is set.
inline bool all(vm m) {
#if LIQUEFY_LANES == 4
  return _mm256_movemask_pd((__m256d)m) == 0xf;
#else
  return _mm512_test_epi64_mask((__m512i)m, (__m512i)m) == 0xff;
#endif
}
inline vd vabs(vd x) { return (vd)((vm)x & (vm{} + 0x7fffffffffffffffLL)); }
inline vd sel(vm m, vd a, vd b) { return m ? a : b; }

struct V {
  vd x, y, z;
};
inline V operator+(const V& a, const V& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V operator-(const V& a, const V& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V operator*(vd s, const V& a) { return {s * a.x, s * a.y, s * a.z}; }
inline V operator*(double s, const V& a) { return {s * a.x, s * a.y, s * a.z}; }
inline vd dot(const V& a, const V& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V cross(const V& a, const V& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline V sel(vm m, const V& a, const V& b) { return {sel(m, a.x, b.x), sel(m, a.y, b.y), sel(m, a.z, b.z)}; }

typedef int vi __attribute__((vector_size(4 * W)));

// Lane l reads base[index[l] + offset] (index already scaled by the record's stride in
// doubles): particles by id, pairs by list index. Hardware gathers: building each register
// from W scalar loads and inserts cost more than the arithmetic.
inline vd load(const double* base, vi index, int offset) {
#if LIQUEFY_LANES == 4
  // The masked forms with every lane enabled: GCC 12 warns that the plain intrinsics'
  // undefined pass-through operand is used uninitialized.
  return _mm256_mask_i32gather_pd(vd{}, base + offset, (__m128i)index, (__m256d)(vm{} - 1), 8);
#else
  return _mm512_mask_i32gather_pd(vd{}, 0xff, (__m256i)index, base + offset, 8);
#endif
}
inline V load3(const double* base, vi index, int offset) {
  return {load(base, index, offset), load(base, index, offset + 1), load(base, index, offset + 2)};
}
inline vd contiguous(const double* x) {
  vd r;
  std::memcpy(&r, x, sizeof r);
  return r;
}
inline vi load_index(const std::uint32_t* index, int stride) {
  vi r;
  std::memcpy(&r, index, sizeof r);
  return r * stride;
}
template <std::size_t stride>
inline void store(double* base, const std::uint32_t* index, std::size_t offset, vd v) {
  for (int l = 0; l < W; ++l) base[index[l] * stride + offset] = v[l];
}
template <std::size_t stride>
inline void store3(double* base, const std::uint32_t* index, std::size_t offset, const V& v) {
  store<stride>(base, index, offset, v.x);
  store<stride>(base, index, offset + 1, v.y);
  store<stride>(base, index, offset + 2, v.z);
}

#if LIQUEFY_LANES == 8
// The nine history components of eight pairs back into their records: an 8 x 8 transpose of
// the first eight (three rounds of two-register shuffles) gives each pair's first eight
// doubles in one register, stored whole; the ninth is stored alone. 24 shuffles and 16
// stores instead of 72 lane extractions and stores.
inline void store_histories(double* hist, const std::uint32_t* p, const vd (&r)[8], vd last) {
#if defined(__clang__)
  // clang has no __builtin_shuffle; __builtin_shufflevector with the same constant lane
  // indices is the same permutation (the `fuzz` preset compiles the DEM reader with clang).
  vd u[8], v[8], t[8];
  for (int k = 0; k < 8; k += 2) {
    u[k] = __builtin_shufflevector(r[k], r[k + 1], 0, 8, 2, 10, 4, 12, 6, 14);
    u[k + 1] = __builtin_shufflevector(r[k], r[k + 1], 1, 9, 3, 11, 5, 13, 7, 15);
  }
  for (int k : {0, 1, 4, 5}) {
    v[k] = __builtin_shufflevector(u[k], u[k + 2], 0, 1, 8, 9, 4, 5, 12, 13);
    v[k + 2] = __builtin_shufflevector(u[k], u[k + 2], 2, 3, 10, 11, 6, 7, 14, 15);
  }
  for (int k = 0; k < 4; ++k) {
    t[k] = __builtin_shufflevector(v[k], v[k + 4], 0, 1, 2, 3, 8, 9, 10, 11);
    t[k + 4] = __builtin_shufflevector(v[k], v[k + 4], 4, 5, 6, 7, 12, 13, 14, 15);
  }
#else
  const vm lo1 = {0, 8, 2, 10, 4, 12, 6, 14}, hi1 = {1, 9, 3, 11, 5, 13, 7, 15};
  const vm lo2 = {0, 1, 8, 9, 4, 5, 12, 13}, hi2 = {2, 3, 10, 11, 6, 7, 14, 15};
  const vm lo4 = {0, 1, 2, 3, 8, 9, 10, 11}, hi4 = {4, 5, 6, 7, 12, 13, 14, 15};
  vd u[8], v[8], t[8];
  for (int k = 0; k < 8; k += 2) {
    u[k] = __builtin_shuffle(r[k], r[k + 1], lo1);
    u[k + 1] = __builtin_shuffle(r[k], r[k + 1], hi1);
  }
  for (int k : {0, 1, 4, 5}) {
    v[k] = __builtin_shuffle(u[k], u[k + 2], lo2);
    v[k + 2] = __builtin_shuffle(u[k], u[k + 2], hi2);
  }
  for (int k = 0; k < 4; ++k) {
    t[k] = __builtin_shuffle(v[k], v[k + 4], lo4);
    t[k + 4] = __builtin_shuffle(v[k], v[k + 4], hi4);
  }
#endif
  // t[l] is pair l's record: u pairs lanes (l, l+1), v lanes (l, l+2), t lanes (l, l+4).
  for (int l = 0; l < 8; ++l) {
    double* record = hist + std::size_t{p[l]} * 9;
    std::memcpy(record, &t[l], sizeof(vd));
    record[8] = last[l];
  }
}
#endif

// rotate_into_tangent_plane()
inline void rotate_into_tangent_plane(V& xi, const V& n) {
  const vd before2 = dot(xi, xi);
  V t = xi - dot(n, xi) * n;
  const vd after2 = dot(t, t);
  const vd factor = sel(after2 > 1e-30 * before2, vsqrt(before2 / after2), vd{});
  t = factor * t;
  xi = sel(before2 == 0.0, xi, t);
}

// spring_force(); `slipping` gets all bits set where the slot slips or sits at the limit.
inline V spring_force(const SpringLaw& law, V& xi, const V& v, vd damping, vd limit, double dt,
                      vm& slipping) {
  const V trial = (-law.k) * xi - damping * v;
  const vd trial2 = dot(trial, trial);
  const vd limit2 = limit * limit;
  const vm stick = trial2 <= limit2;
  const vm at_limit = (trial2 >= limit2 * (1.0 - 1e-9)) & (limit > 0.0);
  slipping = stick ? at_limit : vm{} - 1;
  const V xi_stick = xi + dt * v;
  // Most batches stick in every lane (a static packing: 86 % of them): the slip branch's
  // square root and division only when a lane needs them.
  if (all(stick)) {
    xi = xi_stick;
    return trial;
  }
  const V f_slip = (limit / vsqrt(trial2)) * trial;
  const V xi_slip = (-1.0 / law.k) * (f_slip + damping * v);
  xi = sel(stick, xi_stick, xi_slip);
  return sel(stick, trial, f_slip);
}

// contact_pair() for W overlapping pairs p[0..W), whose branch vector d = x_i - x_j and
// radii compact() left in g at [k, k + W) (contiguous loads instead of eight gathers).
inline void batch(const ContactLaw& law, double dt, const PairKernelData& D, const std::uint32_t* p,
                  const PairGeometry& g, std::size_t k) {
  std::uint32_t ids[2][W];
  for (int l = 0; l < W; ++l) {
    ids[0][l] = D.i[p[l]];
    ids[1][l] = D.j[p[l]];
  }
  const vi a = load_index(ids[0], 3), b = load_index(ids[1], 3);
  const vi p2 = load_index(p, 2), p9 = load_index(p, 9);
  const double* vel = &D.velocity[0].x;
  const double* ang = &D.angular_velocity[0].x;
  const V d = {contiguous(g.dx + k), contiguous(g.dy + k), contiguous(g.dz + k)};
  const vd ri = contiguous(g.ri + k), rj = contiguous(g.rj + k);
  const double* pc = &D.constants[0].a_red;
  const vd a_red = load(pc, p2, 0), c_n = load(pc, p2, 1);
  double* hist = &D.history[0].sliding.x;
  V hs = load3(hist, p9, 0), hr = load3(hist, p9, 3), ho = load3(hist, p9, 6);

  const vd sum_r = ri + rj;
  const vd dist2 = dot(d, d);
  const vd dist = vsqrt(dist2);
  const V n = (1.0 / dist) * d;
  const vd h = sum_r - dist;
  const vd ai = ri - 0.5 * h;
  const vd aj = rj - 0.5 * h;

  const V wi = load3(ang, a, 0), wj = load3(ang, b, 0);
  const V v_ij = load3(vel, a, 0) - load3(vel, b, 0) + cross(n, ai * wi + aj * wj);
  const vd v_n = dot(v_ij, n);
  vd f_n = law.normal.k * h - c_n * v_n;
  if (law.normal.repulsive_only) f_n = sel(f_n < 0.0, vd{}, f_n);
  const vd f_abs = vabs(f_n);

  const V v_s = v_ij - v_n * n;
  rotate_into_tangent_plane(hs, n);
  vm slip;
  const V f_s = spring_force(law.sliding, hs, v_s, law.sliding.gamma_ratio * c_n,
                             law.sliding.mu * f_abs, dt, slip);
  const V force = f_n * n + f_s;
  const V lever = cross(n, f_s);
  V t_i = (-ai) * lever;
  V t_j = (-aj) * lever;

  const V dw = wi - wj;
  if (law.rolling.enabled) {
    const vd a_eff = ai * aj / (ai + aj);
    const V v_r = (-a_eff) * cross(n, dw);
    rotate_into_tangent_plane(hr, n);
    vm r_slip;
    const V f_r = spring_force(law.rolling, hr, v_r, law.rolling.gamma_ratio * c_n,
                               law.rolling.mu * f_abs, dt, r_slip);
    const V t_r = a_eff * cross(n, f_r);
    t_i = t_i + t_r;
    t_j = t_j - t_r;
  }
  if (law.torsion.enabled) {
    const V v_o = (a_red * dot(n, dw)) * n;
    ho = dot(n, ho) * n;
    vm o_slip;
    const V f_o = spring_force(law.torsion, ho, v_o, law.torsion.gamma_ratio * c_n,
                               law.torsion.mu * f_abs, dt, o_slip);
    t_i = t_i + a_red * f_o;
    t_j = t_j - a_red * f_o;
  }

#if LIQUEFY_LANES == 8
  store_histories(hist, p, {hs.x, hs.y, hs.z, hr.x, hr.y, hr.z, ho.x, ho.y}, ho.z);
#else
  store3<9>(hist, p, 0, hs);
  store3<9>(hist, p, 3, hr);
  store3<9>(hist, p, 6, ho);
#endif
  store3<3>(&D.force_i[0].x, p, 0, force);
  store3<3>(&D.torque_i[0].x, p, 0, t_i);
  store3<3>(&D.torque_j[0].x, p, 0, t_j);
  store<1>(D.normal_force, p, 0, f_abs);
  for (int l = 0; l < W; ++l)
    D.state[p[l]] = static_cast<std::uint8_t>(pair_state_touching | (slip[l] != 0 ? pair_state_sliding : 0));
}

// Bit l set where byte l of `bytes` (W state bytes) is non-zero.
inline unsigned nonzero_bytes(const std::uint8_t* bytes) {
#if LIQUEFY_LANES == 4
  std::uint32_t s;
  std::memcpy(&s, bytes, sizeof s);
  const std::uint32_t t = (s | (s >> 1) | (s >> 2) | (s >> 3) | (s >> 4) | (s >> 5) | (s >> 6) | (s >> 7)) & 0x01010101u;
  return (t * 0x01020408u) >> 24;  // byte l's low bit lands on bit 24 + l, no carries
#else
  std::uint64_t s;
  std::memcpy(&s, bytes, sizeof s);
  const std::uint64_t t = (s | (s >> 1) | (s >> 2) | (s >> 3) | (s >> 4) | (s >> 5) | (s >> 6) | (s >> 7)) & 0x0101010101010101ull;
  return static_cast<unsigned>((t * 0x0102040810204080ull) >> 56);
#endif
}

inline unsigned bits(vm m) {
#if LIQUEFY_LANES == 4
  return static_cast<unsigned>(_mm256_movemask_pd((__m256d)m));
#else
  return _mm512_test_epi64_mask((__m512i)m, (__m512i)m);
#endif
}

// The overlap test of pairs [begin, end) (bit for bit the test of contact_pair()): the
// touching ones' indices go to touching[0..), a pair that stopped touching has its history
// erased (separation). Returns the number of touching pairs. touching[] must have room for
// end - begin indices: each batch writes W of them at the current count.
std::size_t compact(const PairKernelData& D, std::size_t begin, std::size_t end, std::uint32_t* touching,
                    const PairGeometry& g) {
  const double* pos = &D.position[0].x;
  std::size_t count = 0, p = begin;
  for (; p + W <= end; p += W) {
    const vi a = load_index(D.i + p, 3), b = load_index(D.j + p, 3);
    const vi a1 = load_index(D.i + p, 1), b1 = load_index(D.j + p, 1);
    const V d = load3(pos, a, 0) - load3(pos, b, 0);
    const vd ri = load(D.radius, a1, 0), rj = load(D.radius, b1, 0);
    const vd sum_r = ri + rj;
    const unsigned touch = bits(~(dot(d, d) >= sum_r * sum_r));
    vi index;
    for (int l = 0; l < W; ++l) index[l] = static_cast<int>(p) + l;
#if LIQUEFY_LANES == 4
    for (int l = 0; l < W; ++l) {
      touching[count] = static_cast<std::uint32_t>(index[l]);
      g.dx[count] = d.x[l];
      g.dy[count] = d.y[l];
      g.dz[count] = d.z[l];
      g.ri[count] = ri[l];
      g.rj[count] = rj[l];
      count += (touch >> l) & 1u;
    }
#else
    const __mmask8 keep = static_cast<__mmask8>(touch);
    // Whole registers stored at the count: entries past it are overwritten later.
    const vd packed_d[5] = {_mm512_maskz_compress_pd(keep, d.x), _mm512_maskz_compress_pd(keep, d.y),
                            _mm512_maskz_compress_pd(keep, d.z), _mm512_maskz_compress_pd(keep, ri),
                            _mm512_maskz_compress_pd(keep, rj)};
    std::memcpy(g.dx + count, &packed_d[0], sizeof(vd));
    std::memcpy(g.dy + count, &packed_d[1], sizeof(vd));
    std::memcpy(g.dz + count, &packed_d[2], sizeof(vd));
    std::memcpy(g.ri + count, &packed_d[3], sizeof(vd));
    std::memcpy(g.rj + count, &packed_d[4], sizeof(vd));
    // Compressed in a register and stored whole (W indices): a compressing store to memory
    // is microcoded on AMD.
    typedef int v16i __attribute__((vector_size(64)));
    v16i wide{};
    for (int l = 0; l < W; ++l) wide[l] = index[l];
    const __m512i packed = _mm512_maskz_compress_epi32(static_cast<__mmask16>(touch), (__m512i)wide);
    std::memcpy(touching + count, &packed, W * sizeof(std::uint32_t));
    count += static_cast<std::size_t>(__builtin_popcount(touch));
#endif
    const unsigned separated = nonzero_bytes(D.state + p) & ~touch & ((1u << W) - 1u);
    if (separated != 0)
      for (int l = 0; l < W; ++l)
        if ((separated >> l) & 1u) {
          D.history[p + l] = ContactHistory{};
          D.state[p + l] = 0;
        }
  }
  for (; p < end; ++p) {
    const V3 d = D.position[D.i[p]] - D.position[D.j[p]];
    const double ri = D.radius[D.i[p]], rj = D.radius[D.j[p]];
    const double sum_r = ri + rj;
    const bool touches = !(dot(d, d) >= sum_r * sum_r);
    touching[count] = static_cast<std::uint32_t>(p);
    g.dx[count] = d.x;
    g.dy[count] = d.y;
    g.dz[count] = d.z;
    g.ri[count] = ri;
    g.rj[count] = rj;
    count += touches ? 1 : 0;
    if (!touches && D.state[p] != 0) {
      D.history[p] = ContactHistory{};
      D.state[p] = 0;
    }
  }
  return count;
}

// Full batches, then the tail padded with the last pair (it computes and stores the same
// values twice: all loads of a batch come before its stores).
void run(const ContactLaw& law, double dt, const PairKernelData& D, const std::uint32_t* touching,
         std::size_t count, const PairGeometry& g) {
  std::size_t k = 0;
  for (; k + W <= count; k += W) {
    // The pair data does not stay in L2 from one step to the next (history and outputs of
    // every listed pair: ~3 MB for the 4913-sphere benchmark): requested two batches ahead,
    // with the j particles' velocities (random ids; the i ids advance with the list).
    if (k + 3 * W <= count)
      for (int l = 0; l < W; ++l) {
        const std::uint32_t q = touching[k + 2 * W + l];
        __builtin_prefetch(&D.history[q], 1);
        __builtin_prefetch(&D.angular_velocity[D.j[q]], 0);
        __builtin_prefetch(&D.velocity[D.j[q]], 0);
      }
    batch(law, dt, D, touching + k, g, k);
  }
  if (k < count) {
    // Padded with the last pair (it computes and stores the same values twice: all loads of
    // a batch come before its stores); g has room for W entries past the count.
    std::uint32_t tail[W];
    for (int l = 0; l < W; ++l) tail[l] = touching[std::min(k + l, count - 1)];
    for (std::size_t e = count; e < k + W; ++e) {
      g.dx[e] = g.dx[count - 1];
      g.dy[e] = g.dy[count - 1];
      g.dz[e] = g.dz[count - 1];
      g.ri[e] = g.ri[count - 1];
      g.rj[e] = g.rj[count - 1];
    }
    batch(law, dt, D, tail, g, k);
  }
}

#if LIQUEFY_LANES == 4
// sum_pair_forces() with x, y, z in one register (the fourth lane is masked off in loads and
// stores, so no element past an array's end is touched). Same additions in the same order;
// a non-touching pair adds +0 (an AND instead of the scalar 0/1 weight, which adds +-0: the
// same, since a sum that starts at +0 never becomes -0).
void sum_pair_forces(const PairSums& S, std::size_t begin, std::size_t end, V3* force, V3* torque) {
  const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);
  for (std::size_t i = begin; i < end; ++i) {
    __m256d f = _mm256_setzero_pd(), t = _mm256_setzero_pd();
    for (std::uint32_t p = S.as_i_offset[i]; p < S.as_i_offset[i + 1]; ++p) {
      const __m256d w = _mm256_castsi256_pd(
          _mm256_set1_epi64x(-static_cast<long long>(S.state[p] & pair_state_touching)));
      f = _mm256_add_pd(f, _mm256_and_pd(w, _mm256_maskload_pd(&S.force_i[p].x, xyz)));
      t = _mm256_add_pd(t, _mm256_and_pd(w, _mm256_maskload_pd(&S.torque_i[p].x, xyz)));
    }
    for (std::uint32_t k = S.as_j_offset[i]; k < S.as_j_offset[i + 1]; ++k) {
      const std::uint32_t p = S.as_j_pair[k];
      const __m256d w = _mm256_castsi256_pd(
          _mm256_set1_epi64x(-static_cast<long long>(S.state[p] & pair_state_touching)));
      f = _mm256_sub_pd(f, _mm256_and_pd(w, _mm256_maskload_pd(&S.force_i[p].x, xyz)));
      t = _mm256_add_pd(t, _mm256_and_pd(w, _mm256_maskload_pd(&S.torque_j[p].x, xyz)));
    }
    _mm256_maskstore_pd(&force[i].x, xyz, f);
    _mm256_maskstore_pd(&torque[i].x, xyz, t);
  }
}
#endif

}  // namespace LIQUEFY_LANES_NS
