#include "identify/network_frequency_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "core/input_error.h"
#include "model/second_order_model.h"

namespace frlq {
namespace {

// The message is built only when thrown (Require(cond, "...") constructs a std::string per call,
// which per frequency cost as much as the 6 x 6 solve).
[[noreturn]] void ThrowNonPositiveFrequency() {
  throw ContractError("NetworkFrequencyModel: frequencies must be > 0 rad/s");
}

double ValueOf(double x) { return x; }
double ValueOf(const FitJet& x) { return x.a; }

// |z| proxy for pivoting, on the value part only (pivot choice must not depend on derivatives).
template <typename T>
double PivotSize(const Complex<T>& z) {
  return std::abs(ValueOf(z.re)) + std::abs(ValueOf(z.im));
}

// y(jw)/u(jw) of one output, by complex Gaussian elimination with partial pivoting on the n x n
// dynamic stiffness. Same equations as SecondOrderFrequencyResponse (second_order_model.h):
//   Z(jw) = K - w^2 M + jw C + jw Kt Ke b b' / (R + jwL),   f = Kt g b / (R + jwL)
// (motor input; Z = K - w^2 M + jw C, f = b for a force input), y = (P + jw V) q. Solving the
// n x n complex system instead of the equivalent 2n x 2n real one with dynamic Eigen matrices
// is about 5x faster with Jets, which the 100 ms fit budget of the 13-state model needs; the
// unit test checks both give the same response.
template <typename T>
std::vector<Complex<T>> SolveDynamicStiffness(const SecondOrderModel<T>& model,
                                              const std::vector<double>& omega_rad_s, int output) {
  const int n = static_cast<int>(model.num_coordinates());
  std::vector<Complex<T>> Z(static_cast<std::size_t>(n) * n);
  std::vector<Complex<T>> f(n);
  std::vector<Complex<T>> out;
  out.reserve(omega_rad_s.size());
  for (const double w_double : omega_rad_s) {
    if (!(w_double > 0.0)) ThrowNonPositiveFrequency();
    const T w(w_double);
    T coupling_real(0.0), coupling_imag(0.0), force_real(1.0), force_imag(0.0);
    if (model.has_motor()) {
      const T R = model.resistance_ohm;
      const T L = model.inductance_h;
      const T denominator = R * R + w * w * L * L;
      const T coupling = model.torque_n_m_a * model.back_emf_v_s_rad;
      coupling_real = coupling * w * w * L / denominator;
      coupling_imag = coupling * w * R / denominator;
      const T gain = model.torque_n_m_a * model.amplifier_gain;
      force_real = gain * R / denominator;
      force_imag = -gain * w * L / denominator;
    }
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const T bb = model.b(i) * model.b(j);
        Z[i * n + j] = {model.K(i, j) - w * w * model.M(i, j) + coupling_real * bb,
                        w * model.C(i, j) + coupling_imag * bb};
      }
      f[i] = {force_real * model.b(i), force_imag * model.b(i)};
    }
    for (int k = 0; k < n; ++k) {
      int pivot = k;
      for (int i = k + 1; i < n; ++i) {
        if (PivotSize(Z[i * n + k]) > PivotSize(Z[pivot * n + k])) pivot = i;
      }
      if (pivot != k) {
        for (int j = k; j < n; ++j) std::swap(Z[k * n + j], Z[pivot * n + j]);
        std::swap(f[k], f[pivot]);
      }
      for (int i = k + 1; i < n; ++i) {
        if (PivotSize(Z[i * n + k]) == 0.0) continue;
        const Complex<T> factor = Z[i * n + k] / Z[k * n + k];
        for (int j = k + 1; j < n; ++j) Z[i * n + j] = Z[i * n + j] - factor * Z[k * n + j];
        f[i] = f[i] - factor * f[k];
      }
    }
    for (int k = n - 1; k >= 0; --k) {
      Complex<T> sum = f[k];
      for (int j = k + 1; j < n; ++j) sum = sum - Z[k * n + j] * f[j];
      f[k] = sum / Z[k * n + k];  // f now holds q
    }
    Complex<T> y{T(0.0), T(0.0)};
    for (int j = 0; j < n; ++j) {
      const Complex<T> row{model.output_position(output, j), w * model.output_velocity(output, j)};
      y = y + row * f[j];
    }
    out.push_back(y);
  }
  return out;
}

// Complex arithmetic on plain doubles (std::complex<double> products go through __muldc3's
// NaN/infinity handling without -ffast-math, several times slower in this inner loop).
struct Cx {
  double re = 0.0, im = 0.0;
};
inline Cx Add(Cx a, Cx b) { return {a.re + b.re, a.im + b.im}; }
inline Cx Mul(Cx a, Cx b) { return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }
inline Cx MulSub(Cx c, Cx a, Cx b) {  // c - a b
  return {c.re - (a.re * b.re - a.im * b.im), c.im - (a.re * b.im + a.im * b.re)};
}
inline Cx Reciprocal(Cx a) {
  // Smith's form of 1 / a (the entries span ~1e-6..1e10: no squaring of |a|).
  if (std::abs(a.re) >= std::abs(a.im)) {
    const double r = a.im / a.re;
    const double d = a.re + a.im * r;
    return {1.0 / d, -r / d};
  }
  const double r = a.re / a.im;
  const double d = a.re * r + a.im;
  return {r / d, -1.0 / d};
}
inline double Size(Cx a) { return std::abs(a.re) + std::abs(a.im); }

}  // namespace

namespace internal {
// The value parts of one assembled model (row-major n x n matrices), the motor scalars with
// their derivatives, and the entries whose derivative is not zero in some Jet direction.
using Dual = Eigen::Matrix<double, kFitJetStride, 1>;

struct NetworkValueParts {
  int n = 0;
  bool motor = false;
  std::vector<double> K, M, C;  // n x n, row-major
  std::vector<double> b, P, V;  // n (P, V: the output's position and velocity rows)
  FitJet R, L, coupling, gain;  // R_a, L_a, K_t K_e, K_t g (derivative parts zero for doubles)
  struct MatrixEntry {
    int i = 0, j = 0;
    Dual dK, dM, dC;
  };
  struct VectorEntry {
    int i = 0;
    Dual db, dP, dV;
  };
  std::vector<MatrixEntry> matrix_entries;  // where some direction moves K, M or C
  std::vector<VectorEntry> vector_entries;  // where some direction moves b, P or V
};
}  // namespace internal

namespace {
using internal::Dual;
using internal::NetworkValueParts;

Dual DualOf(const FitJet& x) { return x.v; }
FitJet AsJet(double x) { return FitJet(x); }
FitJet AsJet(const FitJet& x) { return x; }

template <typename T>
std::shared_ptr<const NetworkValueParts> MakeValueParts(
    const SecondOrderModel<T>& model, int output) {
  using Parts = NetworkValueParts;
  auto parts = std::make_shared<Parts>();
  const int n = static_cast<int>(model.num_coordinates());
  parts->n = n;
  parts->motor = model.has_motor();
  parts->K.resize(n * n);
  parts->M.resize(n * n);
  parts->C.resize(n * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      parts->K[i * n + j] = ValueOf(model.K(i, j));
      parts->M[i * n + j] = ValueOf(model.M(i, j));
      parts->C[i * n + j] = ValueOf(model.C(i, j));
      if constexpr (!std::is_same_v<T, double>) {
        Parts::MatrixEntry e{i, j, DualOf(model.K(i, j)), DualOf(model.M(i, j)),
                             DualOf(model.C(i, j))};
        if (!e.dK.isZero(0.0) || !e.dM.isZero(0.0) || !e.dC.isZero(0.0)) {
          parts->matrix_entries.push_back(e);
        }
      }
    }
    parts->b.push_back(ValueOf(model.b(i)));
    parts->P.push_back(ValueOf(model.output_position(output, i)));
    parts->V.push_back(ValueOf(model.output_velocity(output, i)));
    if constexpr (!std::is_same_v<T, double>) {
      Parts::VectorEntry e{i, DualOf(model.b(i)), DualOf(model.output_position(output, i)),
                           DualOf(model.output_velocity(output, i))};
      if (!e.db.isZero(0.0) || !e.dP.isZero(0.0) || !e.dV.isZero(0.0)) {
        parts->vector_entries.push_back(e);
      }
    }
  }
  if (parts->motor) {
    parts->R = AsJet(model.resistance_ohm);
    parts->L = AsJet(model.inductance_h);
    parts->coupling = AsJet(model.torque_n_m_a * model.back_emf_v_s_rad);
    parts->gain = AsJet(model.torque_n_m_a * model.amplifier_gain);
  }
  return parts;
}

// y(jw)/u(jw) by the same equations as SolveDynamicStiffness (complex LU with partial pivoting
// of the dynamic stiffness per frequency), in doubles, and (T = FitJet) its derivatives from the
// same LU factors by the adjoint: with Z q = f and y = l'q,
//   dy = mu'(df - dZ q) + dl'q,   Z' mu = l   (one more pair of triangular solves),
// where dZ, df, dl are the derivatives of the assembled matrices along each Jet direction, and
// mu'dZ q = sum over the entries that move of dZ_ij mu_i q_j. This is exact: the derivative of
// the solution of the same equations (no truncation), differing from the elimination carried
// out in Jets only by rounding.
//
// Speed: kLanes frequencies are eliminated together, lane l holding frequency l of the block
// (structure-of-arrays; the pivot row is chosen per lane and the swaps are per-lane selects), so
// that every complex operation of the 6 x 6 elimination runs on kLanes frequencies in one
// vector instruction; a scalar elimination of so small a matrix is bound by latency and
// branches (~250 ns per frequency). The reciprocal of a pivot is scaled by its largest part
// (no overflow or underflow of |a|^2 for entries spanning ~1e-6..1e10) instead of Smith's
// branch. The last block is padded with its last frequency.
constexpr int kLanes = 8;
// N doubles in one vector (GCC/Clang vector extension; the compiler maps it onto the target's
// registers), and the matching lane mask (all bits set where true). N = 1 is the scalar path,
// for calls with fewer than kMinimumBlock frequencies (a robust loss evaluates one point per
// call, where a padded block of 8 would cost more than the scalar elimination).
constexpr int kMinimumBlock = 3;
template <int N>
struct LaneTypes {
  typedef double Lanes __attribute__((vector_size(N * sizeof(double))));
  typedef std::int64_t LaneMask __attribute__((vector_size(N * sizeof(double))));
};

template <typename V, typename M>
inline V Select(M mask, V if_true, V if_false) {
  return reinterpret_cast<V>((reinterpret_cast<M>(if_true) & mask) |
                             (reinterpret_cast<M>(if_false) & ~mask));
}
template <typename V>
inline V Abs(V x) {
  using M = decltype(x > x);
  return reinterpret_cast<V>(reinterpret_cast<M>(x) &
                             (M{} + std::numeric_limits<std::int64_t>::max()));
}
template <typename V>
inline V Broadcast(double x) {
  return V{} + x;
}

template <int N>
struct LaneWorkspace {
  using Lanes = typename LaneTypes<N>::Lanes;
  using LaneMask = typename LaneTypes<N>::LaneMask;
  explicit LaneWorkspace(int n)
      : n(n), zr(n * n), zi(n * n), qr(n), qi(n), mr(n), mi(n), pr(n), pi(n), perm(n) {}
  int n;
  std::vector<Lanes> zr, zi;  // [i n + j]: Z, then its LU factors (L below the diagonal)
  std::vector<Lanes> qr, qi;  // [i]: f, then q
  std::vector<Lanes> mr, mi;  // l, then mu (adjoint)
  std::vector<Lanes> pr, pi;  // 1 / U_kk
  std::vector<LaneMask> perm;  // pivot row of step k (as a lane value)
};

// The motor's scalars at one frequency (T = FitJet: with their derivatives, which enter dZ and
// df): jw/(R + jwL) Kt Ke = coupling_real + j coupling_imag, Kt g/(R + jwL) = force.
template <typename T>
struct MotorTerms {
  T coupling_real{0.0}, coupling_imag{0.0}, force_real{1.0}, force_imag{0.0};
};
template <typename T>
MotorTerms<T> MotorTermsAt(const NetworkValueParts& parts, double w) {
  MotorTerms<T> out;
  if (!parts.motor) return out;
  const auto pick = [](const FitJet& x) -> T {
    if constexpr (std::is_same_v<T, double>) {
      return x.a;
    } else {
      return x;
    }
  };
  const T R = pick(parts.R), L = pick(parts.L), coupling = pick(parts.coupling),
          gain = pick(parts.gain);
  const T denominator = R * R + (w * w) * (L * L);
  out.coupling_real = coupling * (w * w) * L / denominator;
  out.coupling_imag = coupling * w * R / denominator;
  out.force_real = gain * R / denominator;
  out.force_imag = -(gain * w) * L / denominator;
  return out;
}

double ValueOfTerm(double x) { return x; }
double ValueOfTerm(const FitJet& x) { return x.a; }

// Eliminates one block of kLanes frequencies: q = Z^-1 f, y = l'q, and (adjoint) mu = Z'^-1 l.
template <int N>
void SolveBlock(const NetworkValueParts& parts, const typename LaneTypes<N>::Lanes& w,
                const typename LaneTypes<N>::Lanes& cr, const typename LaneTypes<N>::Lanes& ci,
                const typename LaneTypes<N>::Lanes& fr, const typename LaneTypes<N>::Lanes& fi,
                bool adjoint, LaneWorkspace<N>& s, typename LaneTypes<N>::Lanes& yr,
                typename LaneTypes<N>::Lanes& yi) {
  using Lanes = typename LaneTypes<N>::Lanes;
  using LaneMask = typename LaneTypes<N>::LaneMask;
  const int n = parts.n;
  const Lanes w2 = w * w;
  Lanes* const zr = s.zr.data();
  Lanes* const zi = s.zi.data();
  Lanes* const qr = s.qr.data();
  Lanes* const qi = s.qi.data();
  Lanes* const mr = s.mr.data();
  Lanes* const mi = s.mi.data();
  for (int i = 0; i < n; ++i) {
    const double bi = parts.b[i];
    for (int j = 0; j < n; ++j) {
      const int ij = i * n + j;
      const double bb = bi * parts.b[j];
      zr[ij] = parts.K[ij] - w2 * parts.M[ij] + cr * bb;
      zi[ij] = w * parts.C[ij] + ci * bb;
    }
    qr[i] = fr * bi;
    qi[i] = fi * bi;
    mr[i] = Broadcast<Lanes>(parts.P[i]);
    mi[i] = w * parts.V[i];
  }
  for (int k = 0; k < n; ++k) {
    // Pivot per lane: the largest |re| + |im| in column k at or below the diagonal.
    LaneMask pivot = LaneMask{} + k;
    Lanes best = Abs(zr[k * n + k]) + Abs(zi[k * n + k]);
    for (int i = k + 1; i < n; ++i) {
      const Lanes size = Abs(zr[i * n + k]) + Abs(zi[i * n + k]);
      const LaneMask larger = size > best;
      best = Select(larger, size, best);
      pivot = (larger & (LaneMask{} + i)) | (~larger & pivot);
    }
    s.perm[k] = pivot;
    // Swap rows k and pivot (whole rows: the stored multipliers move with them).
    for (int i = k + 1; i < n; ++i) {
      const LaneMask swap = pivot == i;
      for (int j = 0; j < n; ++j) {
        const Lanes ar = zr[k * n + j], ai = zi[k * n + j];
        zr[k * n + j] = Select(swap, zr[i * n + j], ar);
        zi[k * n + j] = Select(swap, zi[i * n + j], ai);
        zr[i * n + j] = Select(swap, ar, zr[i * n + j]);
        zi[i * n + j] = Select(swap, ai, zi[i * n + j]);
      }
      const Lanes ar = qr[k], ai = qi[k];
      qr[k] = Select(swap, qr[i], ar);
      qi[k] = Select(swap, qi[i], ai);
      qr[i] = Select(swap, ar, qr[i]);
      qi[i] = Select(swap, ai, qi[i]);
    }
    // 1 / pivot, scaled by its larger part.
    {
      const Lanes a = zr[k * n + k], b = zi[k * n + k];
      const Lanes aa = Abs(a), ab = Abs(b);
      const Lanes scale = 1.0 / Select(aa > ab, aa, ab);
      const Lanes as = a * scale, bs = b * scale;
      const Lanes d = scale / (as * as + bs * bs);
      s.pr[k] = as * d;
      s.pi[k] = -bs * d;
    }
    const Lanes pr = s.pr[k], pi = s.pi[k];
    for (int i = k + 1; i < n; ++i) {
      const Lanes lr = zr[i * n + k], li = zi[i * n + k];
      const Lanes factor_r = lr * pr - li * pi;
      const Lanes factor_i = lr * pi + li * pr;
      zr[i * n + k] = factor_r;
      zi[i * n + k] = factor_i;
      for (int j = k + 1; j < n; ++j) {
        const Lanes ur = zr[k * n + j], ui = zi[k * n + j];
        zr[i * n + j] -= factor_r * ur - factor_i * ui;
        zi[i * n + j] -= factor_r * ui + factor_i * ur;
      }
      const Lanes vr = qr[k], vi = qi[k];
      qr[i] -= factor_r * vr - factor_i * vi;
      qi[i] -= factor_r * vi + factor_i * vr;
    }
  }
  // q <- U^-1 q.
  for (int k = n - 1; k >= 0; --k) {
    Lanes sr = qr[k], si = qi[k];
    for (int j = k + 1; j < n; ++j) {
      const Lanes ur = zr[k * n + j], ui = zi[k * n + j];
      sr -= ur * qr[j] - ui * qi[j];
      si -= ur * qi[j] + ui * qr[j];
    }
    qr[k] = sr * s.pr[k] - si * s.pi[k];
    qi[k] = sr * s.pi[k] + si * s.pr[k];
  }
  // y = l'q (l is still in m).
  yr = Broadcast<Lanes>(0.0);
  yi = Broadcast<Lanes>(0.0);
  for (int j = 0; j < n; ++j) {
    yr += mr[j] * qr[j] - mi[j] * qi[j];
    yi += mr[j] * qi[j] + mi[j] * qr[j];
  }
  if (!adjoint) return;
  // Z' mu = l with P Z = L U: U' a = l (forward), L' c = a (backward), mu = P' c.
  for (int k = 0; k < n; ++k) {
    Lanes sr = mr[k], si = mi[k];
    for (int j = 0; j < k; ++j) {
      const Lanes ur = zr[j * n + k], ui = zi[j * n + k];
      sr -= ur * mr[j] - ui * mi[j];
      si -= ur * mi[j] + ui * mr[j];
    }
    mr[k] = sr * s.pr[k] - si * s.pi[k];
    mi[k] = sr * s.pi[k] + si * s.pr[k];
  }
  for (int k = n - 1; k >= 0; --k) {
    for (int i = k + 1; i < n; ++i) {
      const Lanes lr = zr[i * n + k], li = zi[i * n + k];
      mr[k] -= lr * mr[i] - li * mi[i];
      mi[k] -= lr * mi[i] + li * mr[i];
    }
  }
  for (int k = n - 1; k >= 0; --k) {
    for (int i = k + 1; i < n; ++i) {
      const LaneMask swap = s.perm[k] == i;
      const Lanes ar = mr[k], ai = mi[k];
      mr[k] = Select(swap, mr[i], ar);
      mi[k] = Select(swap, mi[i], ai);
      mr[i] = Select(swap, ar, mr[i]);
      mi[i] = Select(swap, ai, mi[i]);
    }
  }
}


// Frequencies omega[first, first + used) (used <= W; the lanes past `used` repeat the last one)
// appended to `out`.
template <typename T, int W>
void SolveChunk(const NetworkValueParts& parts, const std::vector<double>& omega_rad_s,
                std::size_t first, int used, LaneWorkspace<W>& s, std::vector<Complex<T>>& out) {
  constexpr bool kJets = !std::is_same_v<T, double>;
  using Lanes = typename LaneTypes<W>::Lanes;
  const int n = parts.n;
  {
    Lanes w, cr, ci, fr, fi, yr, yi;
    MotorTerms<T> terms[W];
    for (int l = 0; l < W; ++l) {
      w[l] = omega_rad_s[first + std::min(l, used - 1)];
      if (l < used) terms[l] = MotorTermsAt<T>(parts, w[l]);
      const MotorTerms<T>& t = terms[std::min(l, used - 1)];
      cr[l] = ValueOfTerm(t.coupling_real);
      ci[l] = ValueOfTerm(t.coupling_imag);
      fr[l] = ValueOfTerm(t.force_real);
      fi[l] = ValueOfTerm(t.force_imag);
    }
    SolveBlock<W>(parts, w, cr, ci, fr, fi, kJets, s, yr, yi);
    for (int l = 0; l < used; ++l) {
      if constexpr (!kJets) {
        out.push_back({yr[l], yi[l]});
      } else {
        const double wl = w[l], w2 = wl * wl;
        const auto q = [&](int i) { return Cx{s.qr[i][l], s.qi[i][l]}; };
        const auto mu = [&](int i) { return Cx{s.mr[i][l], s.mi[i][l]}; };
        const MotorTerms<T>& t = terms[l];
        // dy = mu'df - mu'dZ q + dl'q, per direction, as real/imaginary dual parts.
        Dual dre = Dual::Zero(), dim = Dual::Zero();
        for (const auto& e : parts.matrix_entries) {
          const Cx sij = Mul(mu(e.i), q(e.j));
          // dZ_ij = dK - w^2 dM + j w dC;  -dZ_ij s.
          const Dual real = e.dK - w2 * e.dM;
          const Dual imag = wl * e.dC;
          dre -= real * sij.re - imag * sij.im;
          dim -= real * sij.im + imag * sij.re;
        }
        Cx mb{0.0, 0.0}, bq{0.0, 0.0};  // mu'b, b'q
        for (int i = 0; i < n; ++i) {
          const Cx qi = q(i), mi = mu(i);
          mb = Add(mb, Cx{mi.re * parts.b[i], mi.im * parts.b[i]});
          bq = Add(bq, Cx{qi.re * parts.b[i], qi.im * parts.b[i]});
        }
        // Through the motor scalars: dZ has (d coupling) b b', df has (d force) b:
        // -(dcr + j dci)(mu'b)(b'q) + (dfr + j dfi)(mu'b).
        const Cx mbbq = Mul(mb, bq);
        dre += -(t.coupling_real.v * mbbq.re - t.coupling_imag.v * mbbq.im) +
               (t.force_real.v * mb.re - t.force_imag.v * mb.im);
        dim += -(t.coupling_real.v * mbbq.im + t.coupling_imag.v * mbbq.re) +
               (t.force_real.v * mb.im + t.force_imag.v * mb.re);
        // Entries of b, P, V that move: dZ has c (db b' + b db'), df has force db,
        // dl = dP + j w dV.
        const Cx c{t.coupling_real.a, t.coupling_imag.a};
        const Cx force{t.force_real.a, t.force_imag.a};
        for (const auto& e : parts.vector_entries) {
          const Cx qi = q(e.i), mi = mu(e.i);
          // -c (mu_i (b'q) + (mu'b) q_i) db_i + force mu_i db_i + (dP_i + j w dV_i) q_i.
          const Cx t1 = Mul(c, Add(Mul(mi, bq), Mul(mb, qi)));
          const Cx t2 = Mul(force, mi);
          const Cx u{t2.re - t1.re, t2.im - t1.im};
          dre += e.db * u.re + e.dP * qi.re - (wl * e.dV) * qi.im;
          dim += e.db * u.im + e.dP * qi.im + (wl * e.dV) * qi.re;
        }
        out.push_back({FitJet(yr[l], dre), FitJet(yi[l], dim)});
      }
    }
  }
}

template <typename T>
std::vector<Complex<T>> SolveFactorized(const NetworkValueParts& parts,
                                        const std::vector<double>& omega_rad_s) {
  for (const double w : omega_rad_s) {
    if (!(w > 0.0)) ThrowNonPositiveFrequency();
  }
  std::vector<Complex<T>> out;
  out.reserve(omega_rad_s.size());
  const std::size_t count = omega_rad_s.size();
  std::size_t first = 0;
  // Workspaces reused across calls (a robust loss makes one call per point and evaluation;
  // allocating them each time costs about as much as the scalar elimination). One per thread.
  thread_local LaneWorkspace<kLanes> block(0);
  thread_local LaneWorkspace<1> single(0);
  if (block.n != parts.n) block = LaneWorkspace<kLanes>(parts.n);
  if (single.n != parts.n) single = LaneWorkspace<1>(parts.n);
  while (count - first >= static_cast<std::size_t>(kMinimumBlock)) {
    const int used = static_cast<int>(std::min<std::size_t>(kLanes, count - first));
    SolveChunk<T, kLanes>(parts, omega_rad_s, first, used, block, out);
    first += used;
  }
  for (; first < count; ++first) SolveChunk<T, 1>(parts, omega_rad_s, first, 1, single, out);
  return out;
}

double ValuePart(double x) { return x; }
double ValuePart(const FitJet& x) { return x.a; }
double DerivativePart(double, int) { return 0.0; }
double DerivativePart(const FitJet& x, int k) { return x.v[k]; }

// The first-order system of one output, x = [q; q'; i] (motor) or [q; q'] (force input):
//   M q'' + C q' + K q = Kt b i (motor) or b u;   L i' = -R i - Ke b'q' + g u;   y = P q + V q'
// and its derivatives along the Jet directions (none for doubles). M^-1 and its derivative
// d(M^-1) = -M^-1 dM M^-1 are formed from the value part.
template <typename T>
LinearSensitivityModel StateSpaceSensitivity(const SecondOrderModel<T>& model, int output) {
  const Eigen::Index n = model.num_coordinates();
  const Eigen::Index ns = 2 * n + (model.has_motor() ? 1 : 0);
  constexpr int kDirections = std::is_same_v<T, double> ? 0 : kFitJetStride;
  // part(x, -1) = value, part(x, k) = derivative k.
  const auto part = [](const T& x, int k) { return k < 0 ? ValuePart(x) : DerivativePart(x, k); };
  const auto matrix_part = [&](const auto& m, int k) {
    Eigen::MatrixXd out(m.rows(), m.cols());
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      for (Eigen::Index j = 0; j < m.cols(); ++j) out(i, j) = part(m(i, j), k);
    }
    return out;
  };
  const Eigen::MatrixXd M0 = matrix_part(model.M, -1);
  const Eigen::MatrixXd Minv0 = M0.inverse();
  // Builds A, B, C for component k (-1: value; k >= 0: derivative, by the product rule).
  const auto build = [&](int k, Eigen::MatrixXd* A, Eigen::VectorXd* B, Eigen::RowVectorXd* C) {
    const Eigen::MatrixXd K0 = matrix_part(model.K, -1), C0 = matrix_part(model.C, -1);
    const Eigen::VectorXd b0 = matrix_part(model.b, -1);
    Eigen::MatrixXd Minv = Minv0, dMinv = Eigen::MatrixXd::Zero(n, n);
    if (k >= 0) dMinv = -Minv0 * matrix_part(model.M, k) * Minv0;
    // d(X Y) = dX Y + X dY with X = M^-1.
    const auto product = [&](const Eigen::MatrixXd& Y0, const Eigen::MatrixXd& dY) {
      return k < 0 ? Eigen::MatrixXd(Minv * Y0) : Eigen::MatrixXd(dMinv * Y0 + Minv * dY);
    };
    const Eigen::MatrixXd dK = k < 0 ? K0 : matrix_part(model.K, k);
    const Eigen::MatrixXd dC = k < 0 ? C0 : matrix_part(model.C, k);
    const Eigen::MatrixXd db = k < 0 ? Eigen::MatrixXd(b0) : matrix_part(model.b, k);
    *A = Eigen::MatrixXd::Zero(ns, ns);
    *B = Eigen::VectorXd::Zero(ns);
    *C = Eigen::RowVectorXd::Zero(ns);
    if (k < 0) A->block(0, n, n, n) = Eigen::MatrixXd::Identity(n, n);
    A->block(n, 0, n, n) = -product(K0, dK);
    A->block(n, n, n, n) = -product(C0, dC);
    const Eigen::VectorXd Minvb = product(b0, db);
    if (model.has_motor()) {
      // Products of scalars: value or first-order derivative of a*b/c etc. via Jets directly.
      const T kt_b_scale = model.torque_n_m_a;
      const T inv_L = T(1.0) / model.inductance_h;
      const T r_over_l = model.resistance_ohm * inv_L;
      const T ke_over_l = model.back_emf_v_s_rad * inv_L;
      const T g_over_l = model.amplifier_gain * inv_L;
      const double kt = part(kt_b_scale, -1);
      const double dkt = k < 0 ? 0.0 : part(kt_b_scale, k);
      A->block(n, 2 * n, n, 1) = k < 0 ? Eigen::MatrixXd(kt * Minvb)
                                       : Eigen::MatrixXd(dkt * (Minv0 * b0) + kt * Minvb);
      (*A)(2 * n, 2 * n) = -part(r_over_l, k);
      const double kel = part(ke_over_l, -1);
      const double dkel = k < 0 ? 0.0 : part(ke_over_l, k);
      const Eigen::VectorXd back = k < 0 ? Eigen::VectorXd(kel * b0)
                                         : Eigen::VectorXd(dkel * b0 + kel * db);
      A->block(2 * n, n, 1, n) = -back.transpose();
      (*B)(2 * n) = part(g_over_l, k);
    } else {
      B->segment(n, n) = Minvb;
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      (*C)(j) = part(model.output_position(output, j), k);
      (*C)(n + j) = part(model.output_velocity(output, j), k);
    }
  };
  LinearSensitivityModel out;
  build(-1, &out.A, &out.B, &out.C);
  for (int k = 0; k < kDirections; ++k) {
    Eigen::MatrixXd A;
    Eigen::VectorXd B;
    Eigen::RowVectorXd C;
    build(k, &A, &B, &C);
    out.dA.push_back(A);
    out.dB.push_back(B);
    out.dC.push_back(C);
  }
  return out;
}

}  // namespace

NetworkFrequencyModel::NetworkFrequencyModel(MechanicalNetwork network,
                                             std::vector<std::string> free_parameters,
                                             const std::string& output_name,
                                             Eigen::VectorXd base_parameters,
                                             EvaluationMethod method)
    : network_(std::move(network)),
      free_parameters_(std::move(free_parameters)),
      base_(std::move(base_parameters)),
      output_name_(output_name) {
  if (base_.size() == 0) base_ = network_.nominal_parameters();
  if (base_.size() != network_.num_parameters()) {
    throw InputError(network_.file(), "base parameters", std::to_string(base_.size()),
                     std::to_string(network_.num_parameters()) + " values (one per parameter)");
  }
  for (const std::string& name : free_parameters_) {
    const Eigen::Index index = network_.ParameterIndex(name);  // throws InputError when unknown
    if (std::find(free_indices_.begin(), free_indices_.end(), index) != free_indices_.end()) {
      throw InputError(network_.file(), "free parameters", name, "each parameter listed once");
    }
    free_indices_.push_back(index);
  }
  const std::vector<std::string> outputs = network_.output_names();
  const auto it = std::find(outputs.begin(), outputs.end(), output_name);
  if (it == outputs.end()) {
    std::string list;
    for (const auto& o : outputs) list += (list.empty() ? "" : ", ") + o;
    throw InputError(network_.file(), "output", output_name,
                     "an output of the model (" + list + ")");
  }
  output_ = static_cast<int>(it - outputs.begin());
  method_ = method;
}

namespace {
bool SameValue(double a, double b) { return a == b; }
bool SameValue(const FitJet& a, const FitJet& b) { return a.a == b.a && a.v == b.v; }
}  // namespace

template <typename T>
NetworkFrequencyModel::AssemblyCache<T>& NetworkFrequencyModel::Assemble(
    const std::vector<T>& parameters) const {
  AssemblyCache<T>& cache = [this]() -> AssemblyCache<T>& {
    if constexpr (std::is_same_v<T, double>) {
      return double_cache_;
    } else {
      return jet_cache_;
    }
  }();
  bool same = cache.valid && cache.parameters.size() == parameters.size();
  for (std::size_t i = 0; same && i < parameters.size(); ++i) {
    same = SameValue(cache.parameters[i], parameters[i]);
  }
  if (same) return cache;
  Eigen::Matrix<T, Eigen::Dynamic, 1> p(base_.size());
  for (Eigen::Index i = 0; i < base_.size(); ++i) p[i] = T(base_[i]);
  for (std::size_t i = 0; i < free_indices_.size(); ++i) p[free_indices_[i]] = parameters[i];
  cache.model = network_.AssembleSecondOrder<T>(p);
  cache.parameters = parameters;
  cache.valid = true;
  cache.modal.reset();
  cache.modal_tried = false;
  cache.parts.reset();
  return cache;
}

template <typename T>
std::vector<Complex<T>> NetworkFrequencyModel::EvaluateTemplate(
    const std::vector<T>& parameters, const std::vector<double>& omega_rad_s) const {
  Require(parameters.size() == free_indices_.size(),
          "NetworkFrequencyModel: " + std::to_string(parameters.size()) + " values for " +
              std::to_string(free_indices_.size()) + " free parameters");
  AssemblyCache<T>& cache = Assemble(parameters);
  if (method_ == EvaluationMethod::kModal) {
    for (const double w : omega_rad_s) {
      if (!(w > 0.0)) ThrowNonPositiveFrequency();
    }
    if (!cache.modal_tried) {
      cache.modal_tried = true;
      auto modal = std::make_shared<const ModalFrequencyResponse>(
          StateSpaceSensitivity(cache.model, output_));
      if (modal->valid()) cache.modal = std::move(modal);
    }
    if (cache.modal) {
      // Frequencies where the modal sum would cancel are solved directly and spliced in.
      const std::vector<bool> accurate = cache.modal->Accurate(omega_rad_s);
      std::vector<double> direct_omega;
      for (std::size_t k = 0; k < omega_rad_s.size(); ++k) {
        if (!accurate[k]) direct_omega.push_back(omega_rad_s[k]);
      }
      if (!cache.parts) cache.parts = MakeValueParts(cache.model, output_);
      if (direct_omega.size() == omega_rad_s.size()) {
        return SolveFactorized<T>(*cache.parts, omega_rad_s);
      }
      const std::vector<Complex<T>> direct =
          direct_omega.empty() ? std::vector<Complex<T>>()
                               : SolveFactorized<T>(*cache.parts, direct_omega);
      std::vector<Complex<T>> out;
      out.reserve(omega_rad_s.size());
      std::size_t next_direct = 0;
      if constexpr (std::is_same_v<T, double>) {
        const auto r = cache.modal->Response(omega_rad_s);
        for (std::size_t k = 0; k < omega_rad_s.size(); ++k) {
          out.push_back(accurate[k] ? Complex<double>{r[k].real(), r[k].imag()}
                                    : direct[next_direct++]);
        }
      } else {
        const auto r = cache.modal->ResponseAndDerivatives(omega_rad_s);
        for (std::size_t k = 0; k < omega_rad_s.size(); ++k) {
          if (!accurate[k]) {
            out.push_back(direct[next_direct++]);
            continue;
          }
          FitJet re(r.value[k].real()), im(r.value[k].imag());
          for (int d = 0; d < kFitJetStride; ++d) {
            re.v[d] = r.derivative[k][d].real();
            im.v[d] = r.derivative[k][d].imag();
          }
          out.push_back({re, im});
        }
      }
      return out;
    }
  }
  if (method_ == EvaluationMethod::kJetElimination) {
    return SolveDynamicStiffness<T>(cache.model, omega_rad_s, output_);
  }
  // kDirectSolve, and kModal's fallback. A call with fewer frequencies than a lane block (a
  // robust loss evaluates one point per call) is solved by the scalar elimination in Jets:
  // per point it is cheaper than the adjoint's extra setup (measured on the 300-point Huber
  // fit of the shipped 13-state model: 0.80 s against 1.27 s CPU).
  if (omega_rad_s.size() < static_cast<std::size_t>(kMinimumBlock)) {
    return SolveDynamicStiffness<T>(cache.model, omega_rad_s, output_);
  }
  if (!cache.parts) cache.parts = MakeValueParts(cache.model, output_);
  return SolveFactorized<T>(*cache.parts, omega_rad_s);
}

std::vector<Complex<double>> NetworkFrequencyModel::Evaluate(
    const std::vector<double>& parameters, const std::vector<double>& omega_rad_s) const {
  return EvaluateTemplate(parameters, omega_rad_s);
}

std::vector<Complex<FitJet>> NetworkFrequencyModel::Evaluate(
    const std::vector<FitJet>& parameters, const std::vector<double>& omega_rad_s) const {
  return EvaluateTemplate(parameters, omega_rad_s);
}

Eigen::VectorXd NetworkFrequencyModel::FullParameters(
    const std::vector<double>& free_values) const {
  Require(free_values.size() == free_indices_.size(),
          "NetworkFrequencyModel::FullParameters: wrong number of values");
  Eigen::VectorXd p = base_;
  for (std::size_t i = 0; i < free_indices_.size(); ++i) p[free_indices_[i]] = free_values[i];
  return p;
}

std::vector<double> NetworkFrequencyModel::BaseFreeValues() const {
  std::vector<double> values;
  for (const Eigen::Index index : free_indices_) values.push_back(base_[index]);
  return values;
}

}  // namespace frlq
