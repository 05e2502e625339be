#include "tune/design_space.h"

#include <algorithm>
#include <cmath>

#include "core/input_error.h"

namespace frlq {
namespace {

DesignVariable ReadVariable(const std::string& name, const YamlView& node) {
  DesignVariable v;
  v.name = name;
  if (!node.IsMap()) {
    // A bare number is a fixed value.
    v.fixed = true;
    v.value = node.AsDouble();
    return v;
  }
  if (node.Has("value")) {
    node.CheckKeys({"value"});
    v.fixed = true;
    v.value = node.Required("value").AsDouble();
    return v;
  }
  node.CheckKeys({"initial", "lower", "upper", "scale"});
  v.lower = node.Required("lower").AsDouble();
  v.upper = node.Required("upper").AsDouble();
  v.value = node.Required("initial").AsDouble();
  const std::string scale = node.Optional("scale")
                                ? node.Required("scale").AsChoice({"log", "linear"})
                                : std::string("log");
  v.scale = scale == "log" ? VariableScale::kLog : VariableScale::kLinear;
  if (!(v.lower < v.upper)) {
    node.Required("upper").Fail("a value greater than lower = " + std::to_string(v.lower));
  }
  if (v.value < v.lower || v.value > v.upper) {
    node.Required("initial").Fail("a value within [lower, upper] = [" + std::to_string(v.lower) +
                                  ", " + std::to_string(v.upper) + "]");
  }
  if (v.scale == VariableScale::kLog && !(v.lower > 0.0)) {
    node.Required("lower").Fail("a positive lower bound (scale: log)");
  }
  return v;
}

void RequirePositive(const DesignVariable& v, const YamlView& node) {
  const double low = v.fixed ? v.value : v.lower;
  if (!(low > 0.0)) node.Fail("a positive value (fixed value or lower bound)");
}

double ToUnit(const DesignVariable& v, double physical) {
  if (v.scale == VariableScale::kLog) {
    return (std::log10(physical) - std::log10(v.lower)) /
           (std::log10(v.upper) - std::log10(v.lower));
  }
  return (physical - v.lower) / (v.upper - v.lower);
}

double FromUnit(const DesignVariable& v, double unit) {
  if (v.scale == VariableScale::kLog) {
    return std::pow(10.0, std::log10(v.lower) + unit * (std::log10(v.upper) - std::log10(v.lower)));
  }
  return v.lower + unit * (v.upper - v.lower);
}

}  // namespace

const char* ToString(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kFrlq:
      return "frlq";
    case ControllerKind::kPd:
      return "pd";
  }
  return "?";
}

DesignSpace DesignSpace::FromYaml(const YamlView& design) {
  design.CheckKeys({"controller", "variables", "sections"});
  DesignSpace space;
  space.controller_ = design.Required("controller").AsChoice({"frlq", "pd"}) == "frlq"
                          ? ControllerKind::kFrlq
                          : ControllerKind::kPd;
  const YamlView variables = design.Required("variables");
  if (space.controller_ == ControllerKind::kPd) {
    variables.CheckKeys({"kp_per_m", "kd_per_m_s"});
    for (const char* name : {"kp_per_m", "kd_per_m_s"}) {
      const YamlView node = variables.Required(name);
      space.variables_.push_back(ReadVariable(name, node));
    }
    RequirePositive(space.variables_[0], variables.Required("kp_per_m"));
    if (design.Has("sections")) design.Required("sections").Fail("no sections for a PD design");
    return space;
  }
  variables.CheckKeys({"alpha_s", "beta_over_alpha", "q", "r", "integral_weight"});
  for (const char* name : {"alpha_s", "beta_over_alpha", "q"}) {
    const YamlView node = variables.Required(name);
    space.variables_.push_back(ReadVariable(name, node));
    RequirePositive(space.variables_.back(), node);
  }
  {
    const DesignVariable& ratio = space.variables_[1];
    const double low = ratio.fixed ? ratio.value : ratio.lower;
    if (!(low > 1.0)) {
      variables.Required("beta_over_alpha")
          .Fail("beta/alpha > 1 (the paper requires beta > alpha > 0)");
    }
  }
  if (auto r = variables.Optional("r")) {
    space.variables_.push_back(ReadVariable("r", *r));
    RequirePositive(space.variables_.back(), *r);
  } else {
    space.variables_.push_back(DesignVariable{"r", true, 1.0, 0.0, 0.0, VariableScale::kLog});
  }
  if (auto qi = variables.Optional("integral_weight")) {
    space.variables_.push_back(ReadVariable("integral_weight", *qi));
    const DesignVariable& v = space.variables_.back();
    if ((v.fixed ? v.value : v.lower) < 0.0) qi->Fail("a non-negative integral weight");
  } else {
    space.variables_.push_back(
        DesignVariable{"integral_weight", true, 0.0, 0.0, 0.0, VariableScale::kLinear});
  }
  if (auto sections = design.Optional("sections")) {
    int k = 0;
    for (const YamlView& section : sections->Elements()) {
      const std::string type = section.Required("type").AsChoice({"peak", "notch", "first_order"});
      const std::string prefix = "sections[" + std::to_string(k) + "].";
      if (type == "first_order") {
        section.CheckKeys({"type", "alpha_s", "beta_over_alpha"});
        space.section_kinds_.push_back(SectionKind::kFirstOrder);
        for (const char* name : {"alpha_s", "beta_over_alpha"}) {
          space.variables_.push_back(ReadVariable(prefix + name, section.Required(name)));
          RequirePositive(space.variables_.back(), section.Required(name));
        }
      } else {
        section.CheckKeys({"type", "frequency_rad_s", "gain", "denominator_damping"});
        space.section_kinds_.push_back(type == "peak" ? SectionKind::kPeak : SectionKind::kNotch);
        for (const char* name : {"frequency_rad_s", "gain", "denominator_damping"}) {
          space.variables_.push_back(ReadVariable(prefix + name, section.Required(name)));
          RequirePositive(space.variables_.back(), section.Required(name));
        }
        const DesignVariable& gain = space.variables_[space.variables_.size() - 2];
        const double g_lo = gain.fixed ? gain.value : gain.lower;
        const double g_hi = gain.fixed ? gain.value : gain.upper;
        if (type == "peak" && !(g_lo > 1.0)) {
          section.Required("gain").Fail("a peak gain > 1 (zeta_n/zeta_d)");
        }
        if (type == "notch" && !(g_hi < 1.0)) {
          section.Required("gain").Fail("a notch depth < 1 (zeta_n/zeta_d)");
        }
      }
      ++k;
    }
  }
  return space;
}

int DesignSpace::num_free() const {
  int n = 0;
  for (const auto& v : variables_) n += v.fixed ? 0 : 1;
  return n;
}

std::vector<std::string> DesignSpace::free_names() const {
  std::vector<std::string> names;
  for (const auto& v : variables_) {
    if (!v.fixed) names.push_back(v.name);
  }
  return names;
}

Eigen::VectorXd DesignSpace::initial_point() const {
  Eigen::VectorXd x(num_free());
  int i = 0;
  for (const auto& v : variables_) {
    if (!v.fixed) x[i++] = ToUnit(v, v.value);
  }
  return x;
}

std::map<std::string, double> DesignSpace::ToPhysical(
    const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Require(x.size() == num_free(), "DesignSpace::ToPhysical: x has size " +
                                      std::to_string(x.size()) + ", expected " +
                                      std::to_string(num_free()));
  std::map<std::string, double> values;
  int i = 0;
  for (const auto& v : variables_) {
    values[v.name] = v.fixed ? v.value : FromUnit(v, std::clamp(x[i++], 0.0, 1.0));
  }
  return values;
}

Eigen::VectorXd DesignSpace::ToOptimizer(const std::map<std::string, double>& physical) const {
  Eigen::VectorXd x(num_free());
  int i = 0;
  for (const auto& v : variables_) {
    if (v.fixed) continue;
    const auto it = physical.find(v.name);
    Require(it != physical.end(), "DesignSpace::ToOptimizer: missing value of " + v.name);
    x[i++] = ToUnit(v, it->second);
  }
  return x;
}

FrlqWeights WeightsFromValues(const std::map<std::string, double>& values,
                              const std::vector<SectionKind>& section_kinds) {
  const auto get = [&](const std::string& name) {
    const auto it = values.find(name);
    Require(it != values.end(), "WeightsFromValues: missing design variable " + name);
    return it->second;
  };
  FrlqWeights weights;
  weights.input.r = get("r");
  weights.input.sections.clear();
  const double alpha = get("alpha_s");
  weights.input.sections.push_back(FirstOrderWeightSection{alpha, alpha * get("beta_over_alpha")});
  for (std::size_t k = 0; k < section_kinds.size(); ++k) {
    const std::string prefix = "sections[" + std::to_string(k) + "].";
    if (section_kinds[k] == SectionKind::kFirstOrder) {
      const double a = get(prefix + "alpha_s");
      weights.input.sections.push_back(
          FirstOrderWeightSection{a, a * get(prefix + "beta_over_alpha")});
    } else {
      // Peak and notch share the parameterization gain = ζn/ζd (MakePeakSection/MakeNotchSection).
      weights.input.sections.push_back(MakePeakSection(get(prefix + "frequency_rad_s"),
                                                       get(prefix + "gain"),
                                                       get(prefix + "denominator_damping")));
    }
  }
  weights.output.q = get("q");
  weights.output.integral_weight = get("integral_weight");
  return weights;
}

FrlqWeights DesignSpace::ToWeights(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Require(controller_ == ControllerKind::kFrlq, "DesignSpace::ToWeights on a PD design space");
  return WeightsFromValues(ToPhysical(x), section_kinds_);
}

PdGains DesignSpace::ToPdGains(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Require(controller_ == ControllerKind::kPd, "DesignSpace::ToPdGains on an FRLQ design space");
  const auto values = ToPhysical(x);
  return PdGains{values.at("kp_per_m"), values.at("kd_per_m_s")};
}

bool DesignSpace::r_and_q_both_free() const {
  const DesignVariable* r = Find("r");
  const DesignVariable* q = Find("q");
  return r && q && !r->fixed && !q->fixed;
}

const DesignVariable* DesignSpace::Find(const std::string& name) const {
  for (const auto& v : variables_) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

}  // namespace frlq
