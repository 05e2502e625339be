// `frlq init PROBLEM_DIR`: writes a starter problem (model.yaml, design_model.yaml, spec.yaml,
// README.md) that loads as it is: a rigid load driven through an elastic transmission by a
// force/torque input, with every number marked as a placeholder to replace. The directory must
// not exist yet or be empty (nothing is overwritten); after writing, the problem is loaded once
// so that a starter that does not load is a bug here, not a puzzle for the user.
#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "core/input_error.h"
#include "core/result_directory.h"
#include "model/problem.h"

namespace frlq::cli {
namespace {

// The starter's model: docs/model_format.md explains every key.
constexpr const char* kStarterModel = R"frlq(# Starter model written by `frlq init` (docs/model_format.md explains every key). SI units.
# Replace the PLACEHOLDER values with your axis' data and state where each one comes from.
# Structure: a drive (motor + pulley, rotational) pulls a load (translational) through an
# elastic belt or screw (spring k = EA / length plus a damper); the command u is a torque
# (force_input). For a DC motor with armature current use a `motor:` section instead.
name: starter_axis
description: "starter problem: drive + elastic transmission + load"

parameters:
  J_drive: {value: 2.0e-4, unit: kg*m^2, description: "PLACEHOLDER drive inertia (motor + pulley)"}
  b_drive: {value: 1.0e-4, unit: N*m*s/rad, description: "PLACEHOLDER drive bearing friction"}
  r: {value: 0.02, unit: m, description: "PLACEHOLDER pulley radius (belt) or lead / (2 pi) (screw)"}
  torque_per_command: {value: 1.0, unit: N*m/V, description: "PLACEHOLDER amplifier + motor torque per command volt"}
  m_load: {value: 5.0, unit: kg, description: "PLACEHOLDER load mass"}
  b_load: {value: 10.0, unit: N*s/m, description: "PLACEHOLDER guide friction"}
  EA: {value: 5.0e4, unit: N, description: "PLACEHOLDER axial rigidity of the transmission"}
  length_m: {value: 0.5, unit: m, description: "PLACEHOLDER free length of the transmission"}
  b_transmission: {value: 10.0, unit: N*s/m, description: "PLACEHOLDER transmission damping"}

coordinates:
  - {name: drive, kind: rotational, inertia: J_drive, group: drive, description: "drive angle"}
  - {name: load, kind: translational, mass: m_load, group: load, description: "load position against ground"}

springs:
  - name: transmission
    between: [load, drive]
    ratios: [1, r]              # stretch = load - r * drive angle
    axial_rigidity: EA
    length: length_m

dampers:
  - {name: drive_bearings, between: [drive, ground], damping: b_drive}
  - {name: guide, between: [load, ground], damping: b_load}
  - {name: transmission_damping, between: [load, drive], ratios: [1, r], damping: b_transmission}

force_input: {coordinate: drive, ratio: torque_per_command}

outputs:
  - {name: load_position_m, quantity: position, coordinate: load, unit: m, description: "load position (fed back)"}
  - {name: load_velocity_m_s, quantity: velocity, coordinate: load, unit: m/s}
  - {name: drive_position_m, quantity: position, coordinate: drive, scale: r, unit: m, description: "motor encoder, load-equivalent metres"}
)frlq";

constexpr const char* kStarterDesignModel = R"frlq(# Starter design model written by `frlq init`: the rigid-body approximation x/u = K/(s(s + a))
# of model.yaml at its placeholder values, K = torque_per_command / (r (m_load + J_drive / r^2))
# = 1 / (0.02 * 5.5) = 9.09 and a = (b_load + b_drive / r^2) / (m_load + J_drive / r^2) =
# 10.25 / 5.5 = 1.864. Recompute both when you change model.yaml (or identify them).
default: rigid
models:
  rigid:
    description: "rigid-body approximation at the placeholder parameters"
    A: [[0, 1], [0, -1.864]]
    B: [[0], [9.09]]
    C: [[1, 0]]
    state_names: [load_position_m, load_velocity_m_s]
    input_names: [command]
    output_names: [load_position_m]
)frlq";

constexpr const char* kStarterSpec = R"frlq(# Starter specification written by `frlq init` (docs/config_reference.md, "spec.yaml").
# PLACEHOLDER numbers: state your axis' requirements.
description: "move 0.2 m in 1 s into +/- 1 mm, <= 5 % overshoot, |u| <= 10 V"
travel_m: 0.2
settling_time_s: 1.0
settling_band_m: 1.0e-3
overshoot_fraction_max: 0.05
steady_state_error_max_m: 1.0e-3
command_limit_v: 10.0
counts_per_metre: 100000.0
signals:
  position_output: load_position_m
  velocity_output: load_velocity_m_s
  performance_output: load_position_m
  command_input: command
)frlq";

constexpr const char* kStarterReadme = R"frlq(# Starter problem (written by `frlq init`)

Replace every PLACEHOLDER in `model.yaml` and `spec.yaml` with your axis' numbers and write
here where each one comes from (data sheet, measurement, assumption). Then:

    frlq model THIS_DIR                 # states, parameters, modes, gains
    frlq model THIS_DIR --bode out.csv  # frequency response of the performance output

`docs/model_format.md` explains the model keys, `docs/config_reference.md` every problem and
config key.
)frlq";

int RunInitCommand(const std::string& directory) {
  namespace fs = std::filesystem;
  if (directory.empty()) {
    throw InputError("command line", "PROBLEM_DIR", "", "a directory to create");
  }
  std::error_code error;
  if (fs::exists(directory, error)) {
    if (!fs::is_directory(directory, error) || !fs::is_empty(directory, error)) {
      throw InputError("command line", "PROBLEM_DIR", directory,
                       "a new or empty directory (it exists and is not empty; `frlq init` "
                       "overwrites nothing)");
    }
  }
  fs::create_directories(directory, error);
  if (error) {
    throw InputError("command line", "PROBLEM_DIR", directory,
                     "a directory that can be created (" + error.message() + ")");
  }
  const fs::path root(directory);
  WriteFileAtomically((root / "model.yaml").string(), kStarterModel);
  WriteFileAtomically((root / "design_model.yaml").string(), kStarterDesignModel);
  WriteFileAtomically((root / "spec.yaml").string(), kStarterSpec);
  WriteFileAtomically((root / "README.md").string(), kStarterReadme);
  const Problem problem = LoadProblem(directory);  // the starter must load
  std::cout << "Wrote a starter problem to " << directory
            << " (model.yaml: " << problem.truth.num_states()
            << " states; design_model.yaml; spec.yaml; README.md).\nNext: replace the "
               "PLACEHOLDER values, then `frlq model "
            << directory << "`.\n";
  return kExitOk;
}

}  // namespace

void AddInitCommand(CLI::App& root, std::vector<Command>& commands) {
  auto directory = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* app = root.add_subcommand(
      "init", "Write a starter problem (model, design model, spec, README) that loads");
  app->add_option("problem_dir", *directory, "directory to create (new or empty)")->required();
  // Accepted by every command (issue 13): init is instantaneous and prints nothing on stderr.
  app->add_flag("--quiet", *quiet, "nothing on stderr unless an error (init has no progress)");
  // The closure owns the flag's storage: CLI11 writes through the reference given to add_flag
  // while parsing, after this function has returned (a flag whose shared_ptr died here was a
  // heap-use-after-free that ASan caught in cli_progress_quiet).
  commands.push_back({app, [directory, quiet] {
                        static_cast<void>(*quiet);  // nothing to silence: init has no progress
                        return RunInitCommand(*directory);
                      }});
}

}  // namespace frlq::cli
