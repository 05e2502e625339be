// C99 generation. Why the code looks the way it does:
// - Unrolled statements over static const coefficient arrays: the structural zeros of the
//   block-diagonal (or quasi-triangular) realisation cost nothing, the coefficients stay in one
//   place a card's configuration tool can patch, and no loop or index arithmetic remains for a
//   compiler to get wrong on a small DSP.
// - The command is limited inside the controller, so the anti-windup law sees exactly the
//   command the card applies (the same law as control/anti_windup.h, tested against it).
// - Decimal literals with 17 significant digits (double) or 9 (float) round-trip exactly.
// - Fixed point: each row of each matrix gets its own binary point (its largest coefficient at
//   full word length), products accumulate in int64, each row sum is shifted with symmetric
//   rounding (round half away from zero, portable: no right shift of a negative number), and
//   the states saturate at the int32 range instead of wrapping.
#include "export/c_code.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/input_error.h"

namespace frlq {

namespace {

bool IsIdentifier(const std::string& s) {
  if (s.empty() || !(std::islower(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char ch : s) {
    if (!(std::islower(static_cast<unsigned char>(ch)) ||
          std::isdigit(static_cast<unsigned char>(ch)) || ch == '_')) {
      return false;
    }
  }
  return true;
}

std::string Upper(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

// A C identifier from a signal name ("velocity_m_s" stays, "x[1]" becomes "x_1_").
std::string ArgumentName(const std::string& name, std::size_t index) {
  std::string out;
  for (char ch : name) {
    out += std::isalnum(static_cast<unsigned char>(ch)) ? static_cast<char>(std::tolower(ch)) : '_';
  }
  if (out.empty() || std::isdigit(static_cast<unsigned char>(out[0]))) {
    out = "in" + std::to_string(index) + "_" + out;
  }
  return out;
}

std::string Literal(double value, CScalar scalar) {
  char text[64];
  if (scalar == CScalar::kDouble) {
    std::snprintf(text, sizeof text, "%.17g", value);
  } else {
    std::snprintf(text, sizeof text, "%.9g", static_cast<double>(static_cast<float>(value)));
  }
  std::string s = text;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  if (scalar == CScalar::kFloat) s += "f";
  return s;
}

std::string CommentBlock(const std::string& text) {
  std::ostringstream out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out << " * " << line << "\n";
  return out.str();
}

// Shared header text: what the controller is, its realisation and anti-windup law.
std::string Description(const ControllerRealization& r, const CCodeOptions& o,
                        const std::string& arithmetic) {
  std::ostringstream out;
  const StateSpace& s = r.system;
  out << "Sampled controller, period " << s.sample_time_s << " s (" << 1.0 / s.sample_time_s
      << " Hz), " << s.num_states() << " states, " << arithmetic << ".\n"
      << "Inputs:";
  for (std::size_t j = 0; j < s.input_names.size(); ++j) out << " " << s.input_names[j];
  out << "; output: the command (u, the plant's command units).\n"
      << "  u[k]    = C x[k] + D w[k],  u_sat = clamp(u, -limit, +limit)  (returned)\n"
      << "  x[k+1]  = A x[k] + B w[k]   (+ anti-windup, below)\n"
      << "Realisation: " << r.form
      << (r.form == "real_modal"
              ? " (real block-diagonal modal form: one 1x1 block per real pole, one 2x2 block\n"
                "[[s, w], [-w, s]] per complex pair s +- jw; each block is a section whose own\n"
                "coefficients place its pole, so coefficient rounding moves each pole by about the\n"
                "rounding itself; sections scaled to equal input and output norms)"
              : " (real Schur form: orthogonal transform, quasi-triangular A; used because the\n"
                "poles are repeated or nearly so and the modal transform would be ill-conditioned)")
      << ".\nPoles (z):";
  const Eigen::VectorXcd p = s.num_states() ? Poles(s) : Eigen::VectorXcd();
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    out << " " << p[i].real() << (p[i].imag() >= 0 ? "+" : "") << p[i].imag() << "j";
  }
  out << "\nCommand limit: |u_sat| <= command_limit (default " << o.command_limit
      << ", the run's command limit; set the field after init to change it).\n"
      << "Anti-windup (field anti_windup, default " << ToString(o.anti_windup) << "), applied only\n"
      << "when u was clipped:\n"
      << "  NONE              the linear update (only the output is clipped)\n"
      << "  CLAMPING          conditional integration: the states are held (x[k+1] = x[k]) when\n"
      << "                    the update would move C x further beyond the limit\n"
      << "                    (C (x[k+1] - x[k]) * u > 0)\n"
      << "  BACK_CALCULATION  x[k+1] += L (u_sat - u): the weight states are driven by the\n"
      << "                    applied command instead of u (L = the sampled weight input; the\n"
      << "                    integral state, if any, gets no correction)\n";
  if (!o.provenance.empty()) out << "\n" << o.provenance << "\n";
  return out.str();
}

std::vector<std::string> Arguments(const StateSpace& s) {
  std::vector<std::string> args;
  for (Eigen::Index j = 0; j < s.num_inputs(); ++j) {
    const std::string name = static_cast<std::size_t>(j) < s.input_names.size()
                                 ? s.input_names[j]
                                 : "in" + std::to_string(j);
    args.push_back(ArgumentName(name, static_cast<std::size_t>(j)));
  }
  return args;
}

}  // namespace

bool CCodeOptions::IsValid(std::string* error) const {
  if (!IsIdentifier(name)) {
    if (error) *error = "CCodeOptions.name = '" + name + "': must match [a-z_][a-z0-9_]*";
    return false;
  }
  if (!(command_limit > 0.0)) {
    if (error) *error = "CCodeOptions.command_limit must be > 0 (+inf for none)";
    return false;
  }
  return true;
}

std::vector<GeneratedFile> GenerateCCode(const ControllerRealization& r, const CCodeOptions& o) {
  std::string error;
  Require(o.IsValid(&error), "GenerateCCode: " + error);
  const StateSpace& s = r.system;
  Require(s.is_discrete() && s.num_outputs() == 1, "GenerateCCode: discrete single-output only");
  Require(r.back_calculation_gain.size() == s.num_states() || o.anti_windup != AntiWindup::kBackCalculation,
          "GenerateCCode: back-calculation needs the back-calculation gain");
  const CScalar sc = o.scalar;
  const std::string T = sc == CScalar::kDouble ? "double" : "float";
  const std::string P = o.name, U = Upper(o.name);
  const Eigen::Index n = s.num_states(), m = s.num_inputs();
  const std::vector<std::string> args = Arguments(s);
  const bool has_l = r.back_calculation_gain.size() == n && n > 0;

  std::ostringstream h;
  h << "/* " << P << ".h: generated by frlq export. Do not edit; re-export instead.\n *\n"
    << CommentBlock(Description(r, o, T + " arithmetic")) << " */\n"
    << "#ifndef " << U << "_H_\n#define " << U << "_H_\n\n#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
    << "#define " << U << "_NUM_STATES " << n << "\n"
    << "#define " << U << "_SAMPLE_TIME_S " << Literal(s.sample_time_s, CScalar::kDouble) << "\n"
    << "#define " << U << "_ANTI_WINDUP_NONE 0\n"
    << "#define " << U << "_ANTI_WINDUP_CLAMPING 1\n"
    << "#define " << U << "_ANTI_WINDUP_BACK_CALCULATION 2\n"
    << "#define " << U << "_DEFAULT_ANTI_WINDUP " << U << "_ANTI_WINDUP_" << Upper(ToString(o.anti_windup)) << "\n\n"
    << "typedef struct {\n"
    << "  " << T << " x[" << (n > 0 ? n : 1) << "];   /* controller state (realisation coordinates) */\n"
    << "  " << T << " command_limit;  /* |u| limit, command units; > 0 */\n"
    << "  int anti_windup;  /* one of " << U << "_ANTI_WINDUP_* */\n"
    << "  int saturated;    /* the last step clipped the command */\n"
    << "} " << P << "_t;\n\n"
    << "/* Default command limit and anti-windup, zero state. */\n"
    << "void " << P << "_init(" << P << "_t* c);\n"
    << "/* Zero state (e.g. after an amplifier fault); keeps the limit and anti-windup choice. */\n"
    << "void " << P << "_reset(" << P << "_t* c);\n"
    << "/* One servo period: returns the limited command for the inputs sampled now. */\n"
    << T << " " << P << "_step(" << P << "_t* c";
  for (const auto& a : args) h << ", " << T << " " << a;
  h << ");\n\n#ifdef __cplusplus\n}\n#endif\n\n#endif  /* " << U << "_H_ */\n";

  std::ostringstream c;
  c << "/* " << P << ".c: generated by frlq export (see " << P << ".h). */\n"
    << "#include \"" << P << ".h\"\n\n#include <math.h>\n\n";
  auto array2 = [&](const std::string& name, const Eigen::MatrixXd& M) {
    if (M.size() == 0) return;
    c << "static const " << T << " " << name << "[" << M.rows() << "][" << M.cols() << "] = {\n";
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      c << "  {";
      for (Eigen::Index j = 0; j < M.cols(); ++j) c << (j ? ", " : "") << Literal(M(i, j), sc);
      c << "},\n";
    }
    c << "};\n";
  };
  auto array1 = [&](const std::string& name, const Eigen::VectorXd& v) {
    if (v.size() == 0) return;
    c << "static const " << T << " " << name << "[" << v.size() << "] = {";
    for (Eigen::Index j = 0; j < v.size(); ++j) c << (j ? ", " : "") << Literal(v[j], sc);
    c << "};\n";
  };
  array2("kA", s.A);
  array2("kB", s.B);
  array1("kC", s.C.row(0).transpose());
  array1("kD", s.D.row(0).transpose());
  if (has_l) array1("kL", r.back_calculation_gain);
  const std::string limit_default =
      std::isfinite(o.command_limit) ? Literal(o.command_limit, sc)
                                     : (sc == CScalar::kDouble ? "HUGE_VAL" : "HUGE_VALF");
  c << "\nvoid " << P << "_reset(" << P << "_t* c) {\n  int i;\n  for (i = 0; i < " << (n > 0 ? n : 1)
    << "; ++i) c->x[i] = 0;\n  c->saturated = 0;\n}\n\n"
    << "void " << P << "_init(" << P << "_t* c) {\n  c->command_limit = " << limit_default
    << ";\n  c->anti_windup = " << U << "_DEFAULT_ANTI_WINDUP;\n  " << P << "_reset(c);\n}\n\n"
    << T << " " << P << "_step(" << P << "_t* c";
  for (const auto& a : args) c << ", " << T << " " << a;
  c << ") {\n";
  if (n > 0) c << "  " << T << " next[" << n << "];\n";
  c << "  " << T << " u, u_sat;\n  u = ";
  bool first = true;
  auto term = [&](const std::string& coefficient, const std::string& signal) {
    c << (first ? "" : " + ") << coefficient << " * " << signal;
    first = false;
  };
  for (Eigen::Index j = 0; j < n; ++j) {
    if (s.C(0, j) != 0.0) term("kC[" + std::to_string(j) + "]", "c->x[" + std::to_string(j) + "]");
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    if (s.D(0, j) != 0.0) term("kD[" + std::to_string(j) + "]", args[j]);
  }
  if (first) c << "0";
  c << ";\n  u_sat = u > c->command_limit ? c->command_limit"
    << " : (u < -c->command_limit ? -c->command_limit : u);\n"
    << "  c->saturated = u_sat != u;\n";
  if (n == 0) {
    for (const auto& a : args) c << "  (void)" << a << ";\n";
    c << "  return u_sat;\n}\n";
  } else {
    for (Eigen::Index i = 0; i < n; ++i) {
      c << "  next[" << i << "] = ";
      first = true;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (s.A(i, j) != 0.0) {
          term("kA[" + std::to_string(i) + "][" + std::to_string(j) + "]", "c->x[" + std::to_string(j) + "]");
        }
      }
      for (Eigen::Index j = 0; j < m; ++j) {
        if (s.B(i, j) != 0.0) term("kB[" + std::to_string(i) + "][" + std::to_string(j) + "]", args[j]);
      }
      if (first) c << "0";
      c << ";\n";
    }
    c << "  if (c->saturated) {\n";
    if (has_l) {
      c << "    if (c->anti_windup == " << U << "_ANTI_WINDUP_BACK_CALCULATION) {\n";
      for (Eigen::Index i = 0; i < n; ++i) {
        if (r.back_calculation_gain[i] != 0.0) {
          c << "      next[" << i << "] += kL[" << i << "] * (u_sat - u);\n";
        }
      }
      c << "    }\n";
    }
    c << "    if (c->anti_windup == " << U << "_ANTI_WINDUP_CLAMPING) {\n      " << T << " du = ";
    first = true;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (s.C(0, j) != 0.0) {
        term("kC[" + std::to_string(j) + "]", "(next[" + std::to_string(j) + "] - c->x[" + std::to_string(j) + "])");
      }
    }
    if (first) c << "0";
    c << ";\n      if (du * u > 0) return u_sat;  /* hold the states */\n    }\n  }\n";
    for (Eigen::Index i = 0; i < n; ++i) c << "  c->x[" << i << "] = next[" << i << "];\n";
    c << "  return u_sat;\n}\n";
  }
  const std::string stem = P;
  return {{stem + ".h", h.str()}, {stem + ".c", c.str()}};
}

bool FixedPointOptions::IsValid(Eigen::Index num_states, std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error) *error = "FixedPointOptions." + text;
    return false;
  };
  if (coefficient_bits < 8 || coefficient_bits > 24) {
    return fail("coefficient_bits = " + std::to_string(coefficient_bits) + ": must be in [8, 24]");
  }
  if (position_fraction_bits < 0 || position_fraction_bits > 30 || velocity_fraction_bits < 0 ||
      velocity_fraction_bits > 30) {
    return fail("position/velocity_fraction_bits must be in [0, 30]");
  }
  if (!(command_range > 0.0) || !std::isfinite(command_range)) {
    return fail("command_range must be finite and > 0");
  }
  if (state_ranges.size() != num_states) {
    return fail("state_ranges must have one entry per state (" + std::to_string(num_states) + ")");
  }
  for (Eigen::Index i = 0; i < state_ranges.size(); ++i) {
    if (!(state_ranges[i] > 0.0) || !std::isfinite(state_ranges[i])) {
      return fail("state_ranges[" + std::to_string(i) + "] must be finite and > 0");
    }
  }
  return true;
}

namespace {

// Binary point putting `range` at 2^30.
int FractionBitsFor(double range) {
  const int f = static_cast<int>(std::floor(30.0 - std::log2(range)));
  return std::clamp(f, -30, 60);
}

// Quantizes a row of scaled coefficients at `bits`: integers and the shift.
int QuantizeRow(const Eigen::RowVectorXd& g, int bits,
                Eigen::Matrix<long long, 1, Eigen::Dynamic>* out) {
  out->resize(g.size());
  const double largest = g.size() ? g.cwiseAbs().maxCoeff() : 0.0;
  if (!(largest > 0.0)) {
    out->setZero();
    return 0;
  }
  const double top = std::ldexp(1.0, bits - 1) - 1.0;
  int f = static_cast<int>(std::floor((bits - 1) - std::log2(largest)));
  if (std::round(std::ldexp(largest, f)) > top) --f;
  f = std::clamp(f, -40, 62);
  for (Eigen::Index j = 0; j < g.size(); ++j) {
    (*out)[j] = static_cast<long long>(std::round(std::ldexp(g[j], f)));
  }
  return f;
}

}  // namespace

FixedPointController QuantizeController(const ControllerRealization& r,
                                        const FixedPointOptions& options) {
  const StateSpace& s = r.system;
  std::string error;
  Require(options.IsValid(s.num_states(), &error), "QuantizeController: " + error);
  const Eigen::Index n = s.num_states(), m = s.num_inputs();
  FixedPointController q;
  q.options = options;
  for (Eigen::Index i = 0; i < n; ++i) q.state_fraction_bits.push_back(FractionBitsFor(options.state_ranges[i]));
  for (Eigen::Index j = 0; j < m; ++j) {
    const std::string name = static_cast<std::size_t>(j) < s.input_names.size() ? s.input_names[j] : "";
    const bool velocity = name.find("velocity") != std::string::npos ||
                          (name.size() > 4 && name.substr(name.size() - 4) == "_m_s");
    q.input_fraction_bits.push_back(velocity ? options.velocity_fraction_bits
                                             : options.position_fraction_bits);
  }
  q.command_fraction_bits = FractionBitsFor(options.command_range);
  const int W = options.coefficient_bits;
  const auto& fx = q.state_fraction_bits;
  const auto& fw = q.input_fraction_bits;
  const int fu = q.command_fraction_bits;
  q.A.resize(n, n);
  q.B.resize(n, m);
  q.L.resize(n, 1);
  q.C.resize(1, n);
  q.D.resize(1, m);
  q.quantized = s;
  const bool has_l = r.back_calculation_gain.size() == n;
  q.quantized_back_calculation_gain = Eigen::VectorXd::Zero(has_l ? n : 0);
  Eigen::Matrix<long long, 1, Eigen::Dynamic> row;
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::RowVectorXd g(n);
    for (Eigen::Index j = 0; j < n; ++j) g[j] = std::ldexp(s.A(i, j), fx[i] - fx[j]);
    q.a_shift.push_back(QuantizeRow(g, W, &row));
    q.A.row(i) = row;
    for (Eigen::Index j = 0; j < n; ++j) {
      q.quantized.A(i, j) = std::ldexp(static_cast<double>(row[j]), -q.a_shift[i] - (fx[i] - fx[j]));
    }
    g.resize(m);
    for (Eigen::Index j = 0; j < m; ++j) g[j] = std::ldexp(s.B(i, j), fx[i] - fw[j]);
    q.b_shift.push_back(QuantizeRow(g, W, &row));
    q.B.row(i) = row;
    for (Eigen::Index j = 0; j < m; ++j) {
      q.quantized.B(i, j) = std::ldexp(static_cast<double>(row[j]), -q.b_shift[i] - (fx[i] - fw[j]));
    }
    g.resize(1);
    g[0] = has_l ? std::ldexp(r.back_calculation_gain[i], fx[i] - fu) : 0.0;
    q.l_shift.push_back(QuantizeRow(g, W, &row));
    q.L(i, 0) = row[0];
    if (has_l) {
      q.quantized_back_calculation_gain[i] =
          std::ldexp(static_cast<double>(row[0]), -q.l_shift[i] - (fx[i] - fu));
    }
  }
  Eigen::RowVectorXd g(n);
  for (Eigen::Index j = 0; j < n; ++j) g[j] = std::ldexp(s.C(0, j), fu - fx[j]);
  q.c_shift = QuantizeRow(g, W, &row);
  q.C = row;
  for (Eigen::Index j = 0; j < n; ++j) {
    q.quantized.C(0, j) = std::ldexp(static_cast<double>(row[j]), -q.c_shift - (fu - fx[j]));
  }
  g.resize(m);
  for (Eigen::Index j = 0; j < m; ++j) g[j] = std::ldexp(s.D(0, j), fu - fw[j]);
  q.d_shift = QuantizeRow(g, W, &row);
  q.D = row;
  for (Eigen::Index j = 0; j < m; ++j) {
    q.quantized.D(0, j) = std::ldexp(static_cast<double>(row[j]), -q.d_shift - (fu - fw[j]));
  }
  return q;
}

std::vector<GeneratedFile> GenerateFixedPointCCode(const ControllerRealization& r,
                                                   const FixedPointController& q,
                                                   const CCodeOptions& o) {
  std::string error;
  Require(o.IsValid(&error), "GenerateFixedPointCCode: " + error);
  const StateSpace& s = r.system;
  const Eigen::Index n = s.num_states(), m = s.num_inputs();
  Require(static_cast<Eigen::Index>(q.state_fraction_bits.size()) == n && q.B.cols() == m,
          "GenerateFixedPointCCode: the fixed-point controller does not match the realisation");
  const std::string P = o.name, U = Upper(o.name);
  const std::vector<std::string> args = Arguments(s);
  const bool has_l = r.back_calculation_gain.size() == n && n > 0;
  std::ostringstream formats;
  formats << "Fixed point: int32 signals, " << q.options.coefficient_bits
          << "-bit coefficients (sign included), int64 accumulators, symmetric rounding,\n"
          << "saturating int32 states. Signal = integer * 2^-F (F = binary point):\n";
  for (Eigen::Index j = 0; j < m; ++j) {
    formats << "  input " << args[j] << ": F = " << q.input_fraction_bits[j] << " (LSB "
            << std::ldexp(1.0, -q.input_fraction_bits[j]) << ")\n";
  }
  formats << "  command (returned): F = " << q.command_fraction_bits << " (LSB "
          << std::ldexp(1.0, -q.command_fraction_bits) << ")\n";
  for (Eigen::Index i = 0; i < n; ++i) {
    formats << "  state x[" << i << "]: F = " << q.state_fraction_bits[i] << " (range +-"
            << q.options.state_ranges[i] << ")\n";
  }
  std::ostringstream h;
  h << "/* " << P << ".h: generated by frlq export (fixed point). Do not edit; re-export.\n *\n"
    << CommentBlock(Description(r, o, "fixed point") + "\n" + formats.str()) << " */\n"
    << "#ifndef " << U << "_H_\n#define " << U << "_H_\n\n#include <stdint.h>\n\n"
    << "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
    << "#define " << U << "_NUM_STATES " << n << "\n"
    << "#define " << U << "_SAMPLE_TIME_S " << Literal(s.sample_time_s, CScalar::kDouble) << "\n"
    << "#define " << U << "_COEFFICIENT_BITS " << q.options.coefficient_bits << "\n";
  for (Eigen::Index j = 0; j < m; ++j) {
    h << "#define " << U << "_" << Upper(args[j]) << "_FRACTION_BITS " << q.input_fraction_bits[j] << "\n";
  }
  h << "#define " << U << "_COMMAND_FRACTION_BITS " << q.command_fraction_bits << "\n"
    << "#define " << U << "_ANTI_WINDUP_NONE 0\n"
    << "#define " << U << "_ANTI_WINDUP_CLAMPING 1\n"
    << "#define " << U << "_ANTI_WINDUP_BACK_CALCULATION 2\n"
    << "#define " << U << "_DEFAULT_ANTI_WINDUP " << U << "_ANTI_WINDUP_" << Upper(ToString(o.anti_windup)) << "\n\n"
    << "typedef struct {\n  int32_t x[" << (n > 0 ? n : 1) << "];\n"
    << "  int64_t command_limit;  /* |u| limit in command LSB; > 0 */\n"
    << "  int anti_windup;\n  int saturated;\n} " << P << "_t;\n\n"
    << "void " << P << "_init(" << P << "_t* c);\n"
    << "void " << P << "_reset(" << P << "_t* c);\n"
    << "int32_t " << P << "_step(" << P << "_t* c";
  for (const auto& a : args) h << ", int32_t " << a;
  h << ");\n\n#ifdef __cplusplus\n}\n#endif\n\n#endif  /* " << U << "_H_ */\n";

  std::ostringstream c;
  c << "/* " << P << ".c: generated by frlq export (see " << P << ".h). */\n"
    << "#include \"" << P << ".h\"\n\n"
    << "/* a * 2^-f rounded half away from zero (f > 0), without shifting a negative number. */\n"
    << "static int64_t shift_round(int64_t a, int f) {\n"
    << "  if (f <= 0) return a * ((int64_t)1 << -f);\n"
    << "  if (a >= 0) return (a + ((int64_t)1 << (f - 1))) >> f;\n"
    << "  return -((-a + ((int64_t)1 << (f - 1))) >> f);\n}\n\n"
    << "static int32_t saturate32(int64_t a) {\n"
    << "  return a > INT32_MAX ? INT32_MAX : (a < INT32_MIN ? INT32_MIN : (int32_t)a);\n}\n\n";
  auto int_array2 = [&](const std::string& name, const Eigen::Matrix<long long, Eigen::Dynamic, Eigen::Dynamic>& M) {
    if (M.size() == 0) return;
    c << "static const int32_t " << name << "[" << M.rows() << "][" << M.cols() << "] = {\n";
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      c << "  {";
      for (Eigen::Index j = 0; j < M.cols(); ++j) c << (j ? ", " : "") << M(i, j);
      c << "},\n";
    }
    c << "};\n";
  };
  int_array2("kA", q.A);
  int_array2("kB", q.B);
  int_array2("kC", q.C);
  int_array2("kD", q.D);
  if (has_l) int_array2("kL", q.L);
  const double limit_lsb = std::isfinite(o.command_limit)
                               ? std::round(std::ldexp(o.command_limit, q.command_fraction_bits))
                               : 9.0e18;
  c << "\nvoid " << P << "_reset(" << P << "_t* c) {\n  int i;\n  for (i = 0; i < " << (n > 0 ? n : 1)
    << "; ++i) c->x[i] = 0;\n  c->saturated = 0;\n}\n\n"
    << "void " << P << "_init(" << P << "_t* c) {\n  c->command_limit = INT64_C("
    << static_cast<long long>(limit_lsb) << ");\n  c->anti_windup = " << U
    << "_DEFAULT_ANTI_WINDUP;\n  " << P << "_reset(c);\n}\n\n"
    << "int32_t " << P << "_step(" << P << "_t* c";
  for (const auto& a : args) c << ", int32_t " << a;
  c << ") {\n  int64_t acc, u, u_sat;\n";
  if (n > 0) c << "  int32_t next[" << n << "];\n";
  auto sum = [&](const std::string& target, const std::string& coefficient_prefix, Eigen::Index count,
                 auto coefficient_nonzero, auto signal, int shift, const std::string& op) {
    c << "  acc = 0;\n";
    for (Eigen::Index j = 0; j < count; ++j) {
      if (coefficient_nonzero(j)) {
        c << "  acc += (int64_t)" << coefficient_prefix << "[" << j << "] * " << signal(j) << ";\n";
      }
    }
    c << "  " << target << " " << op << " shift_round(acc, " << shift << ");\n";
  };
  sum("u", "kC[0]", n, [&](Eigen::Index j) { return q.C(0, j) != 0; },
      [&](Eigen::Index j) { return "c->x[" + std::to_string(j) + "]"; }, q.c_shift, "=");
  sum("u", "kD[0]", m, [&](Eigen::Index j) { return q.D(0, j) != 0; },
      [&](Eigen::Index j) { return "(int64_t)" + args[j]; }, q.d_shift, "+=");
  c << "  u_sat = u > c->command_limit ? c->command_limit"
    << " : (u < -c->command_limit ? -c->command_limit : u);\n"
    << "  c->saturated = u_sat != u;\n";
  for (Eigen::Index i = 0; i < n; ++i) {
    c << "  {\n    int64_t v;\n";
    sum("v", "kA[" + std::to_string(i) + "]", n, [&](Eigen::Index j) { return q.A(i, j) != 0; },
        [&](Eigen::Index j) { return "c->x[" + std::to_string(j) + "]"; }, q.a_shift[i], "=");
    sum("v", "kB[" + std::to_string(i) + "]", m, [&](Eigen::Index j) { return q.B(i, j) != 0; },
        [&](Eigen::Index j) { return "(int64_t)" + args[j]; }, q.b_shift[i], "+=");
    if (has_l && q.L(i, 0) != 0) {
      c << "  if (c->saturated && c->anti_windup == " << U << "_ANTI_WINDUP_BACK_CALCULATION) "
        << "v += shift_round((int64_t)kL[" << i << "][0] * (u_sat - u), " << q.l_shift[i] << ");\n";
    }
    c << "    next[" << i << "] = saturate32(v);\n  }\n";
  }
  if (n > 0) {
    c << "  if (c->saturated && c->anti_windup == " << U << "_ANTI_WINDUP_CLAMPING) {\n";
    sum("acc", "kC[0]", n, [&](Eigen::Index j) { return q.C(0, j) != 0; },
        [&](Eigen::Index j) { return "((int64_t)next[" + std::to_string(j) + "] - c->x[" + std::to_string(j) + "])"; },
        q.c_shift, "=");
    c << "  if ((acc > 0 && u > 0) || (acc < 0 && u < 0)) return saturate32(u_sat);  /* hold */\n  }\n";
    for (Eigen::Index i = 0; i < n; ++i) c << "  c->x[" << i << "] = next[" << i << "];\n";
  } else {
    for (const auto& a : args) c << "  (void)" << a << ";\n";
  }
  c << "  return saturate32(u_sat);\n}\n";
  return {{P + ".h", h.str()}, {P + ".c", c.str()}};
}

}  // namespace frlq
