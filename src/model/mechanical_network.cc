#include "model/mechanical_network.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "core/yaml_view.h"

namespace frlq {
namespace {

constexpr const char* kGround = "ground";

// Mass matrices whose smallest diagonal entry is below this fraction of the largest cannot be
// inverted reliably in double precision (the state-space A would carry entries ~1e16 times
// larger than the rest); such a description is almost surely a unit error (g for kg, ...).
constexpr double kSingularMassRatio = 1e-12;

std::string FormatNumber(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

bool IsIdentifier(const std::string& name) {
  if (name.empty()) return false;
  if (!(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_')) return false;
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

// A description check that failed: where (key, line) and what.
struct Violation {
  std::string key;
  std::string value;
  std::string expected;
  int line = -1;
};

}  // namespace

class MechanicalNetworkLoader {
 public:
  static MechanicalNetwork Load(const YamlView& root) {
    MechanicalNetwork network;
    network.file_ = root.file();
    if (!root.IsMap()) root.Fail("a mapping with keys parameters, coordinates, springs, ...");
    root.CheckKeys({"name", "description", "parameters", "coordinates", "springs", "dampers",
                    "motor", "force_input", "outputs"});
    network.name_ = root.GetString("name", "");
    LoadParameters(root.Required("parameters"), network);
    LoadCoordinates(root.Required("coordinates"), network);
    if (const auto springs = root.Optional("springs")) {
      for (const YamlView& element : springs->Elements()) LoadConnection(element, true, network);
    }
    if (const auto dampers = root.Optional("dampers")) {
      for (const YamlView& element : dampers->Elements()) LoadConnection(element, false, network);
    }
    const auto motor = root.Optional("motor");
    const auto force = root.Optional("force_input");
    if (motor && force) {
      force->Fail("either 'motor' or 'force_input', not both");
    }
    if (!motor && !force) {
      throw InputError(root.file(), "motor", "",
                       "an input: a 'motor' section or a 'force_input' section", root.line());
    }
    if (motor) {
      LoadMotor(*motor, network);
    } else {
      LoadForceInput(*force, network);
    }
    LoadOutputs(root.Required("outputs"), network);
    CheckUsage(root, network);
    CheckNominalValues(network);
    return network;
  }

 private:
  static ParameterExpression Expression(const YamlView& view, const MechanicalNetwork& network) {
    const std::string text = view.AsString();
    return ParameterExpression::Parse(text, network.parameter_names_, view.file(), view.path(),
                                      view.line());
  }

  static int CoordinateIndex(const YamlView& view, const MechanicalNetwork& network,
                             bool allow_ground) {
    const std::string name = view.AsString();
    if (allow_ground && name == kGround) return -1;
    for (std::size_t k = 0; k < network.coordinates_.size(); ++k) {
      if (network.coordinates_[k].name == name) return static_cast<int>(k);
    }
    std::string list;
    for (const auto& c : network.coordinates_) list += (list.empty() ? "" : ", ") + c.name;
    if (allow_ground) list += ", ground";
    view.Fail("a declared coordinate (unknown coordinate; declared: " + list + ")");
  }

  static void LoadParameters(const YamlView& section, MechanicalNetwork& network) {
    std::set<std::string> seen;
    for (const auto& [name, view] : section.Entries()) {
      if (!IsIdentifier(name) || name == kGround) {
        throw InputError(view.file(), view.path(), name,
                         "a parameter name made of letters, digits and '_' (not 'ground')",
                         view.line());
      }
      if (!seen.insert(name).second) {
        throw InputError(view.file(), view.path(), name, "a unique parameter name (duplicate)",
                         view.line());
      }
      ModelParameter parameter;
      parameter.name = name;
      if (view.IsMap()) {
        view.CheckKeys({"value", "unit", "description"});
        parameter.value = view.Required("value").AsDouble();
        parameter.unit = view.Required("unit").AsString();
        parameter.description = view.GetString("description", "");
      } else {
        view.Fail("a mapping {value: <number>, unit: <text>, description: <text>}");
      }
      network.parameters_.push_back(parameter);
      network.parameter_names_.push_back(name);
    }
    if (network.parameters_.empty()) section.Fail("at least one parameter");
  }

  static void LoadCoordinates(const YamlView& section, MechanicalNetwork& network) {
    std::set<std::string> seen;
    for (const YamlView& view : section.Elements()) {
      view.CheckKeys({"name", "kind", "mass", "inertia", "symbol", "group", "description"});
      MechanicalNetwork::Coordinate coordinate;
      const YamlView name_view = view.Required("name");
      coordinate.name = name_view.AsString();
      if (!IsIdentifier(coordinate.name) || coordinate.name == kGround) {
        name_view.Fail("a coordinate name made of letters, digits and '_' (not 'ground')");
      }
      if (!seen.insert(coordinate.name).second) {
        name_view.Fail("a unique coordinate name (duplicate)");
      }
      const std::string kind = view.Required("kind").AsChoice({"translational", "rotational"});
      coordinate.kind =
          kind == "rotational" ? CoordinateKind::kRotational : CoordinateKind::kTranslational;
      const char* inertia_key = coordinate.kind == CoordinateKind::kRotational ? "inertia" : "mass";
      const char* wrong_key = coordinate.kind == CoordinateKind::kRotational ? "mass" : "inertia";
      if (view.Has(wrong_key)) {
        view.Required(wrong_key).Fail(std::string("'") + inertia_key + "' for a " + kind +
                                      " coordinate");
      }
      coordinate.inertia = Expression(view.Required(inertia_key), network);
      coordinate.symbol = view.GetString("symbol", "");
      coordinate.group = view.GetString("group", "");
      coordinate.description = view.GetString("description", "");
      coordinate.source_key = view.path() + "." + inertia_key;
      coordinate.source_line = view.Required(inertia_key).line();
      network.coordinates_.push_back(coordinate);
    }
    if (network.coordinates_.empty()) section.Fail("at least one coordinate");
  }

  static void CheckElementName(const YamlView& name_view, MechanicalNetwork& network) {
    const std::string name = name_view.AsString();
    if (!IsIdentifier(name)) name_view.Fail("an element name made of letters, digits and '_'");
    for (const auto& c : network.connections_) {
      if (c.name == name) name_view.Fail("a unique spring/damper name (duplicate)");
    }
  }

  static void LoadConnection(const YamlView& view, bool is_spring, MechanicalNetwork& network) {
    if (is_spring) {
      view.CheckKeys(
          {"name", "between", "ratios", "stiffness", "axial_rigidity", "length", "description"});
    } else {
      view.CheckKeys({"name", "between", "ratios", "damping", "description"});
    }
    MechanicalNetwork::Connection connection;
    connection.is_spring = is_spring;
    const YamlView name_view = view.Required("name");
    CheckElementName(name_view, network);
    connection.name = name_view.AsString();
    connection.source_key = view.path();
    connection.source_line = view.line();
    const YamlView between = view.Required("between");
    const std::vector<YamlView> ends = between.Elements();
    if (ends.size() != 2) between.Fail("two coordinate names ([a, b] or [a, ground])");
    int first = CoordinateIndex(ends[0], network, true);
    int second = CoordinateIndex(ends[1], network, true);
    if (first < 0 && second < 0) between.Fail("at most one end at ground");
    if (first == second) between.Fail("two different coordinates");
    ParameterExpression first_ratio, second_ratio;
    if (const auto ratios = view.Optional("ratios")) {
      const std::vector<YamlView> values = ratios->Elements();
      if (values.size() != 2) ratios->Fail("two transmission ratios, one per end");
      first_ratio = Expression(values[0], network);
      second_ratio = Expression(values[1], network);
    }
    if (first < 0) {  // ground written first: swap so that `first` is the moving end
      std::swap(first, second);
      std::swap(first_ratio, second_ratio);
    }
    connection.first = first;
    connection.second = second;
    connection.first_ratio = first_ratio;
    connection.second_ratio = second < 0 ? ParameterExpression() : second_ratio;
    if (is_spring) {
      const bool has_stiffness = view.Has("stiffness");
      const bool has_rigidity = view.Has("axial_rigidity") || view.Has("length");
      if (has_stiffness == has_rigidity) {
        view.Fail("either 'stiffness' (N/m) or both 'axial_rigidity' (N) and 'length' (m)");
      }
      if (has_stiffness) {
        connection.coefficient = Expression(view.Required("stiffness"), network);
      } else {
        connection.coefficient = Expression(view.Required("axial_rigidity"), network);
        connection.length = Expression(view.Required("length"), network);
        connection.has_length = true;
      }
    } else {
      connection.coefficient = Expression(view.Required("damping"), network);
    }
    network.connections_.push_back(connection);
  }

  static void LoadMotor(const YamlView& view, MechanicalNetwork& network) {
    view.CheckKeys({"coordinate", "ratio", "resistance", "inductance", "back_emf",
                    "torque_constant", "amplifier_gain", "description"});
    MechanicalNetwork::Input& input = network.input_;
    network.input_kind_ = InputKind::kMotor;
    input.source_key = view.path();
    input.source_line = view.line();
    input.coordinate = CoordinateIndex(view.Required("coordinate"), network, false);
    if (const auto ratio = view.Optional("ratio")) input.ratio = Expression(*ratio, network);
    input.resistance = Expression(view.Required("resistance"), network);
    input.inductance = Expression(view.Required("inductance"), network);
    input.back_emf = Expression(view.Required("back_emf"), network);
    input.torque_constant = Expression(view.Required("torque_constant"), network);
    if (const auto gain = view.Optional("amplifier_gain")) {
      input.amplifier_gain = Expression(*gain, network);
    }
  }

  static void LoadForceInput(const YamlView& view, MechanicalNetwork& network) {
    view.CheckKeys({"coordinate", "ratio", "description"});
    network.input_kind_ = InputKind::kForce;
    network.input_.source_key = view.path();
    network.input_.source_line = view.line();
    network.input_.coordinate = CoordinateIndex(view.Required("coordinate"), network, false);
    if (const auto ratio = view.Optional("ratio"))
      network.input_.ratio = Expression(*ratio, network);
  }

  static void LoadOutputs(const YamlView& section, MechanicalNetwork& network) {
    std::set<std::string> seen;
    for (const YamlView& view : section.Elements()) {
      view.CheckKeys(
          {"name", "quantity", "coordinate", "scale", "relative_to", "unit", "description"});
      MechanicalNetwork::Output output;
      const YamlView name_view = view.Required("name");
      output.name = name_view.AsString();
      if (!IsIdentifier(output.name)) name_view.Fail("an output name of letters, digits and '_'");
      if (!seen.insert(output.name).second) name_view.Fail("a unique output name (duplicate)");
      output.quantity = view.Required("quantity").AsChoice({"position", "velocity"}) == "velocity"
                            ? MechanicalNetwork::OutputQuantity::kVelocity
                            : MechanicalNetwork::OutputQuantity::kPosition;
      output.coordinate = CoordinateIndex(view.Required("coordinate"), network, false);
      if (const auto relative = view.Optional("relative_to")) {
        output.relative_to = CoordinateIndex(*relative, network, false);
        if (output.relative_to == output.coordinate) {
          relative->Fail("a coordinate other than 'coordinate'");
        }
      }
      if (const auto scale = view.Optional("scale")) output.scale = Expression(*scale, network);
      output.unit = view.Required("unit").AsString();
      output.description = view.GetString("description", "");
      network.outputs_.push_back(output);
    }
    if (network.outputs_.empty()) section.Fail("at least one output");
  }

  static void CheckUsage(const YamlView& root, const MechanicalNetwork& network) {
    // Parameters: each must appear in some expression.
    std::vector<bool> used(network.parameters_.size(), false);
    auto mark = [&used](const ParameterExpression& e) {
      for (Eigen::Index k : e.ReferencedParameters()) used[static_cast<std::size_t>(k)] = true;
    };
    for (const auto& c : network.coordinates_) mark(c.inertia);
    for (const auto& c : network.connections_) {
      mark(c.first_ratio);
      mark(c.second_ratio);
      mark(c.coefficient);
      if (c.has_length) mark(c.length);
    }
    const auto& in = network.input_;
    for (const auto* e : {&in.ratio, &in.resistance, &in.inductance, &in.back_emf,
                          &in.torque_constant, &in.amplifier_gain}) {
      mark(*e);
    }
    for (const auto& o : network.outputs_) mark(o.scale);
    for (std::size_t k = 0; k < used.size(); ++k) {
      if (!used[k]) {
        const YamlView view = root.Required("parameters").Required(network.parameters_[k].name);
        throw InputError(view.file(), view.path(), network.parameters_[k].name,
                         "a parameter used by some element (unused parameter; remove it or "
                         "refer to it)",
                         view.line());
      }
    }
    // Coordinates: each must be touched by a spring, damper or the input.
    std::vector<bool> connected(network.coordinates_.size(), false);
    for (const auto& c : network.connections_) {
      connected[static_cast<std::size_t>(c.first)] = true;
      if (c.second >= 0) connected[static_cast<std::size_t>(c.second)] = true;
    }
    connected[static_cast<std::size_t>(network.input_.coordinate)] = true;
    for (std::size_t k = 0; k < connected.size(); ++k) {
      if (!connected[k]) {
        const auto& c = network.coordinates_[k];
        throw InputError(network.file_, "coordinates[" + std::to_string(k) + "].name", c.name,
                         "a coordinate connected by some spring, damper or the input "
                         "(unconnected coordinate)",
                         c.source_line);
      }
    }
  }

  static void CheckNominalValues(const MechanicalNetwork& network) {
    const Eigen::VectorXd p = network.nominal_parameters();
    std::vector<Violation> violations = FindViolations(network, p);
    if (!violations.empty()) {
      const Violation& v = violations.front();
      throw InputError(network.file_, v.key, v.value, v.expected, v.line);
    }
  }

 public:
  static std::vector<Violation> FindViolations(const MechanicalNetwork& network,
                                               const Eigen::VectorXd& p) {
    std::vector<Violation> out;
    for (Eigen::Index k = 0; k < p.size(); ++k) {
      if (!std::isfinite(p[k])) {
        out.push_back({"parameters." + network.parameters_[static_cast<std::size_t>(k)].name,
                       FormatNumber(p[k]), "a finite number", -1});
      }
    }
    auto describe = [](const ParameterExpression& e, double value) {
      return e.text() + " = " + FormatNumber(value);
    };
    double largest_mass = 0.0;
    for (const auto& c : network.coordinates_) {
      const double value = c.inertia.Evaluate<double>(p);
      if (!(value > 0.0)) {
        out.push_back(
            {c.source_key, describe(c.inertia, value),
             std::string("a positive ") +
                 (c.kind == CoordinateKind::kRotational ? "inertia (kg*m^2)" : "mass (kg)"),
             c.source_line});
      }
      largest_mass = std::max(largest_mass, value);
    }
    if (out.empty()) {
      for (const auto& c : network.coordinates_) {
        const double value = c.inertia.Evaluate<double>(p);
        if (value < kSingularMassRatio * largest_mass) {
          out.push_back({c.source_key, describe(c.inertia, value),
                         "a mass/inertia above " + FormatNumber(kSingularMassRatio) +
                             " times the largest (" + FormatNumber(largest_mass) +
                             "): the mass matrix is singular to working precision",
                         c.source_line});
        }
      }
    }
    for (const auto& c : network.connections_) {
      const std::string coefficient_key =
          c.source_key +
          (c.is_spring ? (c.has_length ? ".axial_rigidity" : ".stiffness") : ".damping");
      const double value = c.coefficient.Evaluate<double>(p);
      if (!(value >= 0.0)) {
        out.push_back({coefficient_key, describe(c.coefficient, value),
                       c.is_spring ? "a non-negative stiffness" : "a non-negative damping",
                       c.source_line});
      }
      if (c.has_length) {
        const double length = c.length.Evaluate<double>(p);
        if (!(length > 0.0)) {
          out.push_back({c.source_key + ".length", describe(c.length, length),
                         "a positive length (m); the carriage offset moved past the end of the "
                         "segment?",
                         c.source_line});
        }
      }
      for (const ParameterExpression* ratio : {&c.first_ratio, &c.second_ratio}) {
        const double r = ratio->Evaluate<double>(p);
        if (!std::isfinite(r)) {
          out.push_back(
              {c.source_key + ".ratios", describe(*ratio, r), "a finite ratio", c.source_line});
        }
      }
    }
    if (network.input_kind_ == InputKind::kMotor) {
      const auto& in = network.input_;
      const double resistance = in.resistance.Evaluate<double>(p);
      const double inductance = in.inductance.Evaluate<double>(p);
      if (!(resistance > 0.0)) {
        out.push_back({in.source_key + ".resistance", describe(in.resistance, resistance),
                       "a positive armature resistance (ohm)", in.source_line});
      }
      if (!(inductance > 0.0)) {
        out.push_back({in.source_key + ".inductance", describe(in.inductance, inductance),
                       "a positive armature inductance (H)", in.source_line});
      }
      for (const ParameterExpression* e :
           {&in.back_emf, &in.torque_constant, &in.amplifier_gain, &in.ratio}) {
        const double value = e->Evaluate<double>(p);
        if (!std::isfinite(value)) {
          out.push_back(
              {in.source_key, describe(*e, value), "a finite motor constant", in.source_line});
        }
      }
    }
    return out;
  }
};

MechanicalNetwork MechanicalNetwork::LoadFile(const std::string& path) {
  return MechanicalNetworkLoader::Load(YamlView::LoadFile(path));
}

MechanicalNetwork MechanicalNetwork::LoadString(const std::string& text,
                                                const std::string& file_label) {
  return MechanicalNetworkLoader::Load(YamlView::LoadString(text, file_label));
}

Eigen::VectorXd MechanicalNetwork::nominal_parameters() const {
  Eigen::VectorXd p(num_parameters());
  for (Eigen::Index k = 0; k < p.size(); ++k) p[k] = parameters_[static_cast<std::size_t>(k)].value;
  return p;
}

bool MechanicalNetwork::HasParameter(const std::string& name) const {
  return std::find(parameter_names_.begin(), parameter_names_.end(), name) !=
         parameter_names_.end();
}

Eigen::Index MechanicalNetwork::ParameterIndex(const std::string& name) const {
  const auto it = std::find(parameter_names_.begin(), parameter_names_.end(), name);
  if (it == parameter_names_.end()) {
    std::string list;
    for (const auto& n : parameter_names_) list += (list.empty() ? "" : ", ") + n;
    throw InputError(file_, "parameter", name, "a parameter of the model (one of: " + list + ")");
  }
  return static_cast<Eigen::Index>(it - parameter_names_.begin());
}

void MechanicalNetwork::SetNominalParameter(const std::string& name, double value) {
  parameters_[static_cast<std::size_t>(ParameterIndex(name))].value = value;
}

std::string MechanicalNetwork::ValidateParameters(const Eigen::VectorXd& p) const {
  if (p.size() != num_parameters()) {
    return "parameter vector has " + std::to_string(p.size()) + " entries, expected " +
           std::to_string(num_parameters());
  }
  const std::vector<Violation> violations = MechanicalNetworkLoader::FindViolations(*this, p);
  std::string message;
  for (const Violation& v : violations) {
    message += (message.empty() ? "" : "; ") + v.key + " = " + v.value + ": expected " + v.expected;
  }
  return message;
}

std::vector<std::string> MechanicalNetwork::coordinate_names() const {
  std::vector<std::string> names;
  for (const auto& c : coordinates_) names.push_back(c.name);
  return names;
}

std::vector<std::string> MechanicalNetwork::output_names() const {
  std::vector<std::string> names;
  for (const auto& o : outputs_) names.push_back(o.name);
  return names;
}

StateSpace MechanicalNetwork::AssembleStateSpace(const Eigen::VectorXd& p) const {
  const std::string problem = ValidateParameters(p);
  if (!problem.empty()) throw InputError(file_, "parameters", problem, "physical parameter values");
  StateSpace system = SecondOrderToStateSpace(AssembleSecondOrder<double>(p));
  // Finite parameters can still overflow in assembly (k1 + k2, M^-1 K with K_belt = 1e308):
  // refuse such a model here, naming the parameters of extreme magnitude, instead of letting a
  // later balancing or Riccati step fail with an internal error.
  if (!system.A.allFinite() || !system.B.allFinite() || !system.C.allFinite() ||
      !system.D.allFinite()) {
    std::string extreme;
    for (Eigen::Index k = 0; k < p.size(); ++k) {
      const double magnitude = std::abs(p[k]);
      if (magnitude > 1e100 || (magnitude > 0.0 && magnitude < 1e-100)) {
        extreme += (extreme.empty() ? "" : ", ") + parameters_[static_cast<std::size_t>(k)].name +
                   " = " + FormatNumber(p[k]);
      }
    }
    throw InputError(file_, "parameters", extreme.empty() ? "(no single extreme value)" : extreme,
                     "parameter values for which the assembled model (A, B, C, D) is finite "
                     "(it overflows)");
  }
  return system;
}

StateSpace MechanicalNetwork::AssembleStateSpace() const {
  return AssembleStateSpace(nominal_parameters());
}

std::vector<MechanicalNetwork::ElementValue> MechanicalNetwork::ElementValues(
    const Eigen::VectorXd& p) const {
  Require(p.size() == num_parameters(), "MechanicalNetwork::ElementValues: wrong parameter count");
  std::vector<ElementValue> out;
  for (const auto& c : coordinates_) {
    out.push_back({c.name, "inertia", c.inertia.Evaluate<double>(p),
                   c.kind == CoordinateKind::kRotational ? "kg*m^2" : "kg"});
  }
  for (const auto& c : connections_) {
    double value = c.coefficient.Evaluate<double>(p);
    if (c.has_length) value /= c.length.Evaluate<double>(p);
    // The unit of the coefficient is that of the stretch c_i q_i - c_j q_j: metres when the
    // moving end is translational or carries a ratio, else radians. Report by the first end.
    const bool rotational_stretch =
        coordinates_[static_cast<std::size_t>(c.first)].kind == CoordinateKind::kRotational &&
        c.first_ratio.ReferencedParameters().empty() && c.first_ratio.text() == "1";
    const std::string unit = c.is_spring ? (rotational_stretch ? "N*m/rad" : "N/m")
                                         : (rotational_stretch ? "N*m*s/rad" : "N*s/m");
    out.push_back({c.name, c.is_spring ? "spring" : "damper", value, unit});
  }
  return out;
}

std::string PositionStateName(const MechanicalNetwork::Coordinate& coordinate) {
  return coordinate.name +
         (coordinate.kind == CoordinateKind::kRotational ? "_angle_rad" : "_position_m");
}

std::string VelocityStateName(const MechanicalNetwork::Coordinate& coordinate) {
  return coordinate.name +
         (coordinate.kind == CoordinateKind::kRotational ? "_rate_rad_s" : "_velocity_m_s");
}

}  // namespace frlq
