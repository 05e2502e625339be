"""The bad-input corpus (issue 15, must-have 8): one row per case, run by bad_input_corpus.py.

A case is a command line run in a temporary copy of configs/, problems/ and results/, after its
mutations of shipped files (or new files) have been applied. It expects exit status 2 (bad input)
with a message that names `file` and matches `match` (the key, line or value), and no change to
any file (a previous result above all). A few cases (rc=0) check that an accepted variant of a
shipped file (UTF-8 byte-order mark, CRLF line ends) really is accepted.

Mutations are text edits of the shipped file, so that comments, order and everything not
mutated stay as shipped: sub (regex replace, must match), add (append), drop (delete lines),
and whole-file replacements (text, binary, huge, directory, removed).
"""
import os
import re
import shutil

TUNE = "configs/tune_iibm_frlq.yaml"
PEAK = "configs/tune_iibm_frlq_peak.yaml"
PD = "configs/tune_iibm_pd.yaml"
EVAL = "configs/paper_table2.yaml"
DESIGNS = "configs/paper_designs.csv"
IDENT = "configs/identify_iibm.yaml"
RUN = "configs/run_iibm_axis1.yaml"
BATCH = "configs/batch_stroke_sweep.yaml"
EXCITE = "configs/excite_iibm_closed_loop.yaml"
FRF = "configs/frf_iibm_closed_loop.yaml"
TUNED = "results/tune_iibm_frlq"
PROBLEM = "problems/iibm_axis1"
MODEL = PROBLEM + "/model.yaml"
SPEC = PROBLEM + "/spec.yaml"
DESIGN_MODEL = PROBLEM + "/design_model.yaml"
CSV = PROBLEM + "/data/eq1_analyzer_0p1_6hz.csv"
CALIBRATED = "results/identify_iibm/calibrated_parameters.yaml"


# ---- mutations of a text ----------------------------------------------------------------------
def sub(pattern, replacement, count=1):
    def apply(text):
        new, n = re.subn(pattern, replacement, text, count=count, flags=re.M)
        if n == 0:
            raise ValueError(f"pattern /{pattern}/ not found")
        return new
    return apply


def add(extra):
    return lambda text: text + ("" if text.endswith("\n") else "\n") + extra


def drop(pattern):
    def apply(text):
        lines = text.splitlines(keepends=True)
        kept = [l for l in lines if not re.search(pattern, l)]
        if len(kept) == len(lines):
            raise ValueError(f"pattern /{pattern}/ not found")
        return "".join(kept)
    return apply


def crlf():
    return lambda text: text.replace("\r\n", "\n").replace("\n", "\r\n")


def bom():
    return lambda text: "\ufeff" + text


# ---- what to put at a path ---------------------------------------------------------------------
class Edit:
    """The shipped file at `path` (or at `source`) with text mutations applied."""

    def __init__(self, path, *ops, source=None):
        self.path, self.ops, self.source = path, ops, source or path

    def apply(self, work):
        with open(os.path.join(work, self.source), encoding="utf-8", newline="") as f:
            text = f.read()
        for op in self.ops:
            text = op(text)
        with open(os.path.join(work, self.path), "w", encoding="utf-8", newline="") as f:
            f.write(text)


class Text:
    def __init__(self, path, content):
        self.path, self.content = path, content

    def apply(self, work):
        full = os.path.join(work, self.path)
        os.makedirs(os.path.dirname(full) or ".", exist_ok=True)
        data = self.content if isinstance(self.content, bytes) else self.content.encode()
        with open(full, "wb") as f:
            f.write(data)


class Huge:
    """A file of `megabytes` MiB of plausible lines (a data file given as a config, say)."""

    def __init__(self, path, megabytes, line="x: 1\n"):
        self.path, self.megabytes, self.line = path, megabytes, line

    def apply(self, work):
        block = (self.line * (65536 // len(self.line) + 1)).encode()[:65536]
        with open(os.path.join(work, self.path), "wb") as f:
            for _ in range(self.megabytes * 16 + 1):
                f.write(block)


class Directory:
    def __init__(self, path):
        self.path = path

    def apply(self, work):
        full = os.path.join(work, self.path)
        if os.path.isfile(full):
            os.remove(full)
        os.makedirs(full, exist_ok=True)


class Remove:
    def __init__(self, path):
        self.path = path

    def apply(self, work):
        full = os.path.join(work, self.path)
        if os.path.isdir(full):
            shutil.rmtree(full)
        elif os.path.exists(full):
            os.remove(full)


BINARY = bytes(range(256)) * 64


class Case:
    def __init__(self, name, argv, mutations=(), file=None, match=None, rc=2, xfail=None):
        self.name, self.argv, self.mutations = name, argv, list(mutations)
        self.file, self.match, self.rc, self.xfail = file, match, rc, xfail

    def prepare(self, work):
        for m in self.mutations:
            m.apply(work)


def line_of(path_text, pattern):
    for number, line in enumerate(path_text.splitlines(), 1):
        if re.search(pattern, line):
            return number
    raise ValueError(pattern)


def cases(source):
    def shipped(path):
        with open(os.path.join(source, path), encoding="utf-8") as f:
            return f.read()

    out = []

    def case(*args, **kwargs):
        out.append(Case(*args, **kwargs))

    # Lines the messages must name (computed from the shipped files, so a reformatted config
    # moves the expectation with it).
    tune_objective_line = line_of(shipped(TUNE), r"^objective:")
    tune_lines = len(shipped(TUNE).splitlines())

    # =========================== frlq model ======================================================
    M = ["model", PROBLEM]
    def model_case(name, *ops, match, rc=2, argv=None):
        case("model_" + name, argv or M, [Edit(MODEL, *ops)], MODEL, match, rc)

    model_case("unknown_top_key", sub(r"^parameters:", "parameterz:"), match=r"parameterz")
    model_case("duplicate_top_key", add("name: other_name\n"),
               match=r"'name'.*duplicate.*line \d+")
    model_case("duplicate_parameter", sub(r"^(  J_m: .*)$", r"\1\n  J_m: {value: 1.0}"),
               match=r"J_m.*duplicate")
    model_case("duplicate_coordinate_key", sub(r"^(    symbol: theta_m)$", r"\1\n    symbol: t2"),
               match=r"symbol.*duplicate")
    model_case("parameter_nan", sub(r"J_m: \{value: 0.00396", "J_m: {value: .nan"),
               match=r"J_m.*finite|J_m.*nan")
    model_case("parameter_inf", sub(r"J_m: \{value: 0.00396", "J_m: {value: .inf"),
               match=r"J_m.*finite|J_m.*inf")
    model_case("parameter_text", sub(r"J_m: \{value: 0.00396", "J_m: {value: heavy"),
               match=r"J_m.*heavy.*number")
    model_case("parameter_sequence", sub(r"J_m: \{value: 0.00396", "J_m: {value: [1, 2]"),
               match=r"J_m.*(sequence|number)")
    model_case("parameter_missing_value", sub(r"J_m: \{value: 0.00396, ", "J_m: {"),
               match=r"J_m.*value")
    model_case("negative_mass", sub(r"M: \{value: 14.97", "M: {value: -14.97"),
               match=r"(mass|M\b).*positive")
    model_case("zero_mass", sub(r"M: \{value: 14.97", "M: {value: 0"), match=r"positive")
    model_case("belt_1e308", sub(r"K_belt: \{value: 1.544e7", "K_belt: {value: 1e308"),
               match=r"K_belt")
    model_case("belt_negative", sub(r"K_belt: \{value: 1.544e7", "K_belt: {value: -1.544e7"),
               match=r"K_belt|stiffness")
    model_case("resistance_zero", sub(r"R_a: \{value: 1.765", "R_a: {value: 0"),
               match=r"resistance")
    model_case("inductance_negative", sub(r"L_a: \{value: 14.6e-3", "L_a: {value: -1"),
               match=r"inductance")
    model_case("tiny_mass_singular", sub(r"M: \{value: 14.97", "M: {value: 1e-300"),
               match=r"mass|singular")
    model_case("offset_beyond_segment",
               sub(r"carriage_offset_m: \{value: 0.0", "carriage_offset_m: {value: 0.7"),
               match=r"length")
    model_case("spring_unknown_coordinate", sub(r"between: \[carriage, motor\]",
                                                "between: [carriage, motorr]"),
               match=r"motorr")
    model_case("expression_unknown_parameter", sub(r'axial_rigidity: "K_belt \* L_segment"',
                                                   'axial_rigidity: "K_belt * L_segmentt"'),
               match=r"L_segmentt")
    model_case("expression_syntax", sub(r'axial_rigidity: "K_belt \* L_segment"',
                                        'axial_rigidity: "K_belt * * L_segment"'),
               match=r"axial_rigidity|expression")
    model_case("coordinate_kind", sub(r"kind: rotational", "kind: spinning"), match=r"spinning")
    model_case("coordinate_unknown_key", sub(r"^(    symbol: theta_p2)$", r"\1\n    colour: red"),
               match=r"colour")
    model_case("key_is_sequence", add("[a, b]: 1\n"), match=r"key")
    model_case("key_is_mapping", add("? {a: 1}\n: 2\n"), match=r"key")
    model_case("output_unknown_coordinate",
               sub(r"quantity: position, coordinate: beam1", "quantity: position, coordinate: beam9"),
               match=r"beam9")
    model_case("output_quantity", sub(r"quantity: velocity, coordinate: carriage,",
                                      "quantity: jerk, coordinate: carriage,"),
               match=r"jerk")
    model_case("motor_unknown_coordinate", sub(r"^  coordinate: motor$", "  coordinate: rotor"),
               match=r"rotor")
    model_case("springs_not_sequence", sub(r"^springs:\n", "springs: 3\nunused_springs:\n"),
               match=r"springs|unused_springs")
    model_case("duplicate_coordinate_name",
               sub(r"  - name: pulley2\n", "  - name: motor\n"), match=r"motor")
    model_case("yaml_syntax", sub(r"^(  J_m: \{value: 0.00396)", r"\1 [[["),
               match=r"YAML|line \d+")
    model_case("tab_indent", sub(r"^  J_m:", "\tJ_m:"), match=r"YAML|line \d+")
    case("model_empty_file", M, [Text(MODEL, "")], MODEL, r"expected")
    case("model_only_comment", M, [Text(MODEL, "# nothing\n")], MODEL, r"expected")
    case("model_scalar_document", M, [Text(MODEL, "just text\n")], MODEL, r"mapping|expected")
    case("model_binary", M, [Text(MODEL, BINARY)], MODEL, r"NUL|binary|YAML")
    case("model_huge", M, [Huge(MODEL, 2)], MODEL, r"at most 1 MiB")
    case("model_directory", M, [Directory(MODEL)], MODEL, r"directory")
    case("model_missing", M, [Remove(MODEL)], MODEL, r"no such file|missing|not found|exist")
    case("model_bom_crlf_bad_key", M,
         [Edit(MODEL, sub(r"^parameters:", "parameterz:"), crlf(), bom())], MODEL,
         r":(\d+): 'parameterz'")
    case("model_bom_crlf_accepted", M, [Edit(MODEL, crlf(), bom())], rc=0)
    case("model_spec_missing", M, [Remove(SPEC)], SPEC, r"no such file|missing|exist")
    case("model_spec_duplicate", M, [Edit(SPEC, add("travel_m: 1.0\n"))], SPEC,
         r"travel_m.*duplicate")
    case("model_spec_travel_negative", M, [Edit(SPEC, sub(r"^travel_m: 0.5588", "travel_m: -1"))],
         SPEC, r"travel_m")
    case("model_spec_unknown_key", M, [Edit(SPEC, add("travel_mm: 558.8\n"))], SPEC,
         r"travel_mm")
    case("model_design_model_not_square", M,
         [Edit(DESIGN_MODEL, sub(r"A: \[\[0, 1\], \[0, -25\]\]", "A: [[0, 1, 2], [0, -25]]"))],
         DESIGN_MODEL, r"\bA\b|rows|columns")
    case("model_design_model_nan", M,
         [Edit(DESIGN_MODEL, sub(r"B: \[\[0\], \[9\]\]", "B: [[0], [.nan]]"))], DESIGN_MODEL,
         r"finite|number")
    case("model_design_model_default_unknown", M,
         [Edit(DESIGN_MODEL, sub(r"^default: rounded", "default: squared"))], DESIGN_MODEL,
         r"squared")
    case("model_design_model_duplicate", M,
         [Edit(DESIGN_MODEL, sub(r"^(    A: \[\[0, 1\], \[0, -25\]\])$", r"\1\n    A: [[1]]"))],
         DESIGN_MODEL, r"'models.rounded.A'|\bA\b.*duplicate")
    # CLI flags of `frlq model`
    case("model_points_huge", M + ["--points", "2000000000"], file=None, match=r"--points")
    case("model_points_one", M + ["--points", "1"], file=None, match=r"--points")
    case("model_points_text", M + ["--points", "many"], file=None, match=r"--points")
    case("model_points_overflow", M + ["--points", "1e12"], file=None, match=r"--points")
    case("model_from_hz_negative", M + ["--from-hz", "-1"], file=None, match=r"from-hz")
    case("model_from_above_to", M + ["--from-hz", "10", "--to-hz", "1"], file=None,
         match=r"from-hz")
    case("model_to_hz_inf", M + ["--to-hz", "inf"], file=None, match=r"to-hz")
    case("model_to_hz_nan", M + ["--to-hz", "nan"], file=None, match=r"to-hz")
    case("model_unknown_flag", M + ["--frobnicate"], file=None, match=r"frobnicate")
    case("model_problem_missing", ["model", "problems/no_such_problem"],
         file="problems/no_such_problem", match=r"exist|no such|missing|problem directory")
    case("model_problem_name_too_long", ["model", "x" * 300], file=None,
         match=r"xxxxxxxx.*problem directory")
    case("model_problem_is_file", ["model", CALIBRATED], file=CALIBRATED,
         match=r"director|folder|model.yaml|parameters")
    case("model_output_unknown", M + ["--output", "carriage_acceleration"], file=None,
         match=r"carriage_acceleration")
    case("model_bode_directory", M + ["--bode", "results"], file="results", match=r"--bode")
    case("model_bode_input_file", M + ["--bode", MODEL], file=MODEL, match=r"--bode")
    P = "params.yaml"
    MP = M + ["--parameters", P]
    def params_case(name, content, match, rc=2):
        case("model_parameters_" + name, MP, [Text(P, content)], P if rc == 2 else None, match, rc)
    params_case("unknown_parameter", "parameters:\n  K_beltt: 1.0e7\n", r"K_beltt")
    params_case("nan", "parameters:\n  K_belt: .nan\n", r"K_belt")
    params_case("text", "parameters:\n  K_belt: stiff\n", r"K_belt.*stiff")
    params_case("sequence", "parameters:\n  K_belt: [1, 2]\n", r"K_belt")
    params_case("duplicate", "parameters:\n  K_belt: 1.0e7\n  K_belt: 2.0e7\n",
                r"K_belt.*duplicate.*line 2|:3:.*K_belt.*duplicate")
    # Named: the model description whose assembled matrices overflow, and the parameter.
    case("model_parameters_belt_1e308", MP, [Text(P, "parameters:\n  K_belt: 1e308\n")], MODEL,
         r"K_belt = 1e\+308.*finite")
    params_case("negative_mass", "parameters:\n  M: -3\n", r"\bM\b|mass")
    params_case("not_mapping", "parameters: [1, 2]\n", r"parameters")
    params_case("unknown_top_key", "parameterz:\n  K_belt: 1.0e7\n", r"parameterz")
    params_case("empty", "", r"expected")
    params_case("binary", BINARY, r"NUL|binary|YAML")
    params_case("bom_crlf_accepted", "\ufeffparameters:\r\n  K_belt: 1.5e7\r\n", None, rc=0)
    case("model_parameters_missing", MP, [], P, r"no such file")
    case("model_parameters_directory", MP, [Directory(P)], P, r"directory")
    case("model_parameters_huge", MP, [Huge(P, 2)], P, r"at most 1 MiB")

    # =========================== frlq tune =======================================================
    T = ["tune", TUNE]
    def tune_case(name, *ops, match, config=TUNE, xfail=None, file=None):
        case("tune_" + name, ["tune", config], [Edit(config, *ops)], file or config, match,
             xfail=xfail)

    tune_case("unknown_key", add("objectiv: settling_time\n"), match=r"objectiv\b.*known key")
    tune_case("duplicate_objective", add("objective: settling_time\n"),
              match=rf":{tune_lines + 1}: 'objective'.*duplicate.*line {tune_objective_line}")
    tune_case("duplicate_nested", sub(r"^(  horizon_s: 1.5)$", r"\1\n  horizon_s: 3.0"),
              match=r"horizon_s.*duplicate")
    tune_case("missing_output_directory", drop(r"^output_directory:"),
              match=r"output_directory.*missing")
    tune_case("missing_problem", drop(r"^problem:"), match=r"problem.*missing")
    tune_case("missing_objective", drop(r"^objective:"), match=r"objective.*missing")
    tune_case("objective_unknown", sub(r"^objective: .*$", "objective: happiness"),
              match=r"happiness.*one of")
    tune_case("objective_sequence", sub(r"^objective: .*$", "objective: [settling_time]"),
              match=r"objective")
    tune_case("objective_mapping", sub(r"^objective: .*$", "objective: {a: 1}"),
              match=r"objective")
    tune_case("horizon_1e308", sub(r"^  horizon_s: 1.5", "  horizon_s: 1e308"),
              match=r"horizon_s.*samples")
    tune_case("horizon_nan", sub(r"^  horizon_s: 1.5", "  horizon_s: .nan"),
              match=r"horizon_s.*(finite|number)")
    tune_case("horizon_inf", sub(r"^  horizon_s: 1.5", "  horizon_s: .inf"),
              match=r"horizon_s.*(finite|number)")
    tune_case("horizon_negative", sub(r"^  horizon_s: 1.5", "  horizon_s: -1.5"),
              match=r"horizon_s.*positive")
    tune_case("horizon_zero", sub(r"^  horizon_s: 1.5", "  horizon_s: 0"),
              match=r"horizon_s.*positive")
    tune_case("horizon_text", sub(r"^  horizon_s: 1.5", "  horizon_s: long"),
              match=r"horizon_s.*number")
    tune_case("horizon_sequence", sub(r"^  horizon_s: 1.5", "  horizon_s: [1.5]"),
              match=r"horizon_s.*number")
    tune_case("servo_rate_1e308", sub(r"^  servo_rate_hz: 1000", "  servo_rate_hz: 1e308"),
              match=r"servo_rate_hz.*samples")
    tune_case("servo_rate_negative", sub(r"^  servo_rate_hz: 1000", "  servo_rate_hz: -1000"),
              match=r"servo_rate_hz")
    tune_case("servo_rate_text", sub(r"^  servo_rate_hz: 1000", "  servo_rate_hz: fast"),
              match=r"servo_rate_hz.*number")
    tune_case("discretization_unknown", sub(r"^  discretization: zoh", "  discretization: foh"),
              match=r"foh.*one of")
    tune_case("evaluation_unknown_key", sub(r"^(  horizon_s: 1.5)", r"\1\n  horizon: 2"),
              match=r"evaluation.horizon\b")
    tune_case("variable_lower_above_upper",
              sub(r"q: \{initial: 1000.0, lower: 1.0, upper: 1.0e7",
                  "q: {initial: 1000.0, lower: 1.0e8, upper: 1.0e7"), match=r"\bq\b")
    tune_case("variable_initial_outside",
              sub(r"q: \{initial: 1000.0,", "q: {initial: 1.0e9,"), match=r"\bq\b")
    tune_case("variable_scale_unknown",
              sub(r"q: \{initial: 1000.0, lower: 1.0, upper: 1.0e7, scale: log\}",
                  "q: {initial: 1000.0, lower: 1.0, upper: 1.0e7, scale: cubic}"),
              match=r"cubic")
    tune_case("variable_unknown_name", sub(r"^    q: \{", "    qq: {"), match=r"qq")
    tune_case("variable_nan_bound", sub(r"lower: 0.001, upper: 0.5", "lower: .nan, upper: 0.5"),
              match=r"alpha_s.*lower|finite")
    tune_case("variable_negative_log", sub(r"lower: 0.001, upper: 0.5", "lower: -0.001, upper: 0.5"),
              match=r"alpha_s|positive")
    tune_case("controller_unknown", sub(r"^  controller: frlq", "  controller: pid"),
              match=r"pid")
    tune_case("design_missing", drop(r"^design:$"), match=r"design|variables|YAML")
    tune_case("backend_unknown", sub(r"^  backend: nlopt", "  backend: gradient_descent"),
              match=r"gradient_descent")
    tune_case("num_starts_zero", sub(r"^  num_starts: 2", "  num_starts: 0"),
              match=r"num_starts|starts")
    tune_case("num_starts_fraction", sub(r"^  num_starts: 2", "  num_starts: 2.5"),
              match=r"num_starts.*integer")
    tune_case("max_evaluations_huge", sub(r"^  max_evaluations: 6000", "  max_evaluations: 1e12"),
              match=r"max_evaluations.*integer")
    tune_case("max_evaluations_negative", sub(r"^  max_evaluations: 6000", "  max_evaluations: -5"),
              match=r"max_evaluations")
    tune_case("seed_fraction", sub(r"^  seed: 1", "  seed: 1.5"), match=r"seed")
    tune_case("algorithm_unknown", sub(r"global_algorithm: none", "global_algorithm: MAGIC"),
              match=r"MAGIC")
    tune_case("constraints_unknown_key", sub(r"^constraints:\n", "constraints:\n  speed_limit: 3\n"),
              match=r"speed_limit")
    tune_case("constraint_nan", sub(r"^constraints:\n", "constraints:\n  command_limit_v: .nan\n"),
              match=r"command_limit_v")
    tune_case("constraint_negative", sub(r"^constraints:\n", "constraints:\n  command_limit_v: -10\n"),
              match=r"command_limit_v")
    tune_case("settling_beyond_horizon", sub(r"^constraints:\n", "constraints:\n  settling_time_s: 5.0\n"),
              match=r"settling_time_s")
    tune_case("constraint_text", sub(r"^constraints:\n", "constraints:\n  settling_time_s: soon\n"),
              match=r"settling_time_s")
    tune_case("constraints_sequence", sub(r"^constraints:\n(  .*\n)*", "constraints: [settling_time_s]\n"),
              match=r"constraints")
    tune_case("offsets_empty", sub(r"carriage_offset_m: \[.*\]", "carriage_offset_m: []"),
              match=r"carriage_offset_m")
    tune_case("offsets_scalar", sub(r"carriage_offset_m: \[.*\]", "carriage_offset_m: 0.0"),
              match=r"carriage_offset_m")
    tune_case("offsets_beyond_segment",
              sub(r"carriage_offset_m: \[.*\]", "carriage_offset_m: [0.9]"),
              match=r"length|offset")
    tune_case("offsets_nan", sub(r"carriage_offset_m: \[.*\]", "carriage_offset_m: [.nan]"),
              match=r"carriage_offset_m")
    tune_case("offsets_1e308", sub(r"carriage_offset_m: \[.*\]", "carriage_offset_m: [1e308]"),
              match=r"carriage_offset_m|length")
    tune_case("sweep_unknown_parameter", sub(r"carriage_offset_m: \[", "carriage_offset_mm: ["),
              match=r"carriage_offset_mm")
    tune_case("sweep_duplicate_parameter",
              sub(r"^(    carriage_offset_m: \[.*)$", r"\1\n    carriage_offset_m: [0.1]"),
              match=r"carriage_offset_m.*duplicate")
    tune_case("samples_count_huge", sub(r"^models:\n", "models:\n  samples: {count: 1000000000, relative_sd: {K_belt: 0.1}}\n"),
              match=r"count")
    tune_case("models_unknown_key", sub(r"^(models:)$", r"\1\n  temperatures: [20]"),
              match=r"temperatures")
    tune_case("parameters_file_missing", sub(r"^parameters_file: .*$",
                                             "parameters_file: results/none.yaml"),
              match=r"no such file", file="results/none.yaml")
    tune_case("parameters_file_directory", sub(r"^parameters_file: .*$",
                                               "parameters_file: results"),
              match=r"directory", file="results")
    # The config's own key is named (fuzz finding tune_config/problem_folder_missing.yaml).
    tune_case("problem_missing", sub(r"^problem: .*$", "problem: problems/nothing_here"),
              match=r"'problem'.*problems/nothing_here.*problem folder holding spec.yaml")
    tune_case("design_model_unknown", sub(r"^design_model: rounded", "design_model: squared"),
              match=r"squared")
    tune_case("key_is_sequence", add("[objective]: settling_time\n"), match=r"key")
    tune_case("formulation_unknown", add("formulation: psychic\n"), match=r"psychic")
    tune_case("description_mapping", sub(r"^description: .*$", "description: {a: 1}"),
              match=r"description")
    tune_case("output_directory_sequence", sub(r"^output_directory: .*$",
                                               "output_directory: [results/x]"),
              match=r"output_directory")
    tune_case("output_directory_dot", sub(r"^output_directory: .*$", "output_directory: ."),
              match=r"output_directory|'\.'")
    tune_case("output_directory_results_root", sub(r"^output_directory: .*$",
                                                   "output_directory: results"),
              match=r"output_directory|results")
    tune_case("output_directory_configs", sub(r"^output_directory: .*$",
                                              "output_directory: configs"),
              match=r"output_directory|configs")
    tune_case("output_directory_file", sub(r"^output_directory: .*$",
                                           f"output_directory: {CALIBRATED}"),
              match=r"output_directory|calibrated_parameters")
    tune_case("peak_lower_above_upper",
              sub(r"frequency_rad_s: \{initial: 36.0, lower: 20.0, upper: 80.0",
                  "frequency_rad_s: {initial: 36.0, lower: 90.0, upper: 80.0"),
              match=r"frequency_rad_s", config=PEAK)
    tune_case("peak_section_type", sub(r"- type: peak", "- type: valley"), match=r"valley",
              config=PEAK)
    tune_case("peak_unknown_key", sub(r"^(      gain: \{)", r"      width: 3\n\1"),
              match=r"width", config=PEAK)
    tune_case("pd_variable_unknown", sub(r"^    kp_per_m:", "    ki_per_m:"), match=r"ki_per_m",
              config=PD)
    tune_case("pd_variable_nan", sub(r"kd_per_m_s: \{initial: 1.0,", "kd_per_m_s: {initial: .nan,"),
              match=r"kd_per_m_s", config=PD)
    case("tune_empty_file", T, [Text(TUNE, "")], TUNE, r"expected")
    case("tune_scalar_document", T, [Text(TUNE, "tune please\n")], TUNE, r"mapping|expected")
    case("tune_sequence_document", T, [Text(TUNE, "- a\n- b\n")], TUNE, r"mapping|expected")
    case("tune_binary", T, [Text(TUNE, BINARY)], TUNE, r"NUL|binary|YAML")
    case("tune_huge", T, [Huge(TUNE, 200 // 100)], TUNE, r"at most 1 MiB")
    case("tune_directory", T, [Directory(TUNE)], TUNE, r"directory")
    case("tune_missing", T, [Remove(TUNE)], TUNE, r"no such file|not exist")
    case("tune_bom_crlf_bad_key", T,
         [Edit(TUNE, add("objectiv: settling_time\n"), crlf(), bom())], TUNE,
         rf":{tune_lines + 1}: 'objectiv'")
    case("tune_billion_laughs", T,
         [Text(TUNE, "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
             f"{chr(98 + i)}: &{chr(98 + i)} [*{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, "
             f"*{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, "
             f"*{chr(97 + i)}, *{chr(97 + i)}]\n" for i in range(8)))], TUNE,
         r"nodes|expected")
    case("tune_deep_nesting", T, [Text(TUNE, "a: " + "[" * 5000 + "]" * 5000 + "\n")], TUNE,
         r"expected")
    case("tune_long_value_excerpt", T,
         [Edit(TUNE, sub(r"^objective: .*$", "objective: " + "x" * 100000))], TUNE,
         r"x{60}\u2026'")
    case("tune_no_config_argument", ["tune"], file=None, match=r"config|required")
    case("tune_unknown_flag", T + ["--turbo"], file=None, match=r"turbo")
    # The global verification (issue 10 item 5): --verify N and the verification section.
    case("tune_verify_zero", T + ["--verify", "0"], file=None, match=r"--verify.*'0'")
    case("tune_verify_negative", T + ["--verify", "-3"], file=None, match=r"--verify")
    case("tune_verify_huge", T + ["--verify", "1000000"], file=None, match=r"--verify.*1000000")
    case("tune_verify_text", T + ["--verify", "many"], file=None, match=r"--verify|many")
    tune_case("verification_samples_zero", add("verification: {samples: 0}\n"),
              match=r"verification\.samples.*'0'.*sample count")
    tune_case("verification_samples_negative", add("verification: {samples: -8}\n"),
              match=r"verification\.samples.*'-8'")
    tune_case("verification_landscape_unknown",
              add("verification: {landscape: [alpha_s, kp_per_m]}\n"),
              match=r"verification\.landscape\[1\].*kp_per_m.*free design variable")
    case("tune_calibrated_parameters_nan", T,
         [Edit(CALIBRATED, sub(r"K_belt: [0-9.e+]+", "K_belt: .nan"))], CALIBRATED,
         r"K_belt")
    case("tune_calibrated_parameters_unknown", T,
         [Edit(CALIBRATED, sub(r"K_belt: ([0-9.e+]+)", r"K_beltt: \1"))], CALIBRATED,
         r"K_beltt")
    case("tune_calibrated_parameters_1e308", T,
         [Edit(CALIBRATED, sub(r"K_belt: [0-9.e+]+", "K_belt: 1e308"))], None, r"K_belt")

    # =========================== frlq evaluate ===================================================
    E = ["evaluate", EVAL]
    def eval_case(name, *ops, match, xfail=None, file=EVAL):
        case("evaluate_" + name, E, [Edit(EVAL, *ops)], file, match, xfail=xfail)

    eval_case("unknown_key", add("outputs: results/x\n"), match=r"outputs")
    eval_case("duplicate_key", add("design_model: exact\n"), match=r"design_model.*duplicate")
    eval_case("missing_problem", drop(r"^problem:"), match=r"problem.*missing")
    eval_case("missing_pd", sub(r"^pd:", "pd_old:"), match=r"pd_old|pd\b")
    eval_case("horizon_1e308", sub(r"^  horizon_s: 1.5", "  horizon_s: 1e308"),
              match=r"horizon_s.*samples|samples.*horizon_s")
    eval_case("horizon_nan", sub(r"^  horizon_s: 1.5", "  horizon_s: .nan"), match=r"horizon_s")
    eval_case("horizon_negative", sub(r"^  horizon_s: 1.5", "  horizon_s: -2"),
              match=r"horizon_s")
    eval_case("servo_rate_1e308", sub(r"^  servo_rate_hz: 1000", "  servo_rate_hz: 1e308"),
              match=r"servo_rate_hz.*samples|samples.*servo_rate_hz")
    eval_case("servo_rate_negative", sub(r"^  servo_rate_hz: 1000", "  servo_rate_hz: -1"),
              match=r"servo_rate_hz")
    eval_case("servo_rate_inf", sub(r"^  servo_rate_hz: 1000", "  servo_rate_hz: .inf"),
              match=r"servo_rate_hz")
    eval_case("disturbance_simulation_1e308", add("disturbance_simulation_s: 1e308\n"),
              match=r"disturbance_simulation_s")
    eval_case("discretization_unknown", sub(r"^  discretization: zoh", "  discretization: euler"),
              match=r"euler")
    eval_case("feedback_unknown_output", sub(r"^(  horizon_s: 1.5)",
                                             r"\1\n  position_output: carriage_pos"),
              match=r"carriage_pos\b")
    eval_case("feedback_velocity_unknown", sub(r"^(  horizon_s: 1.5)",
                                               r"\1\n  velocity_output: motor_speed"),
              match=r"motor_speed")
    eval_case("feedback_sequence", sub(r"^(  horizon_s: 1.5)",
                                       r"\1\n  position_output: [carriage_position_m]"),
              match=r"position_output")
    eval_case("evaluation_unknown_key", sub(r"^(  horizon_s: 1.5)", r"\1\n  horizon: 2"),
              match=r"evaluation.horizon\b")
    eval_case("evaluation_duplicate_key", sub(r"^(  horizon_s: 1.5)", r"\1\n  horizon_s: 2"),
              match=r"horizon_s.*duplicate")
    eval_case("margins_section", add("margins: {num_points: 1000000000}\n"), match=r"margins")
    to_grid = sub(r"method: optimizer", "method: grid")
    eval_case("pd_count_huge", to_grid, sub(r"kp_per_m: \{min: 5, max: 2000\}",
                                            "kp_per_m: {min: 5, max: 2000, count: 1000000000}"),
              match=r"kp_per_m.*count")
    eval_case("pd_count_fraction", to_grid, sub(r"kp_per_m: \{min: 5, max: 2000\}",
                                                "kp_per_m: {min: 5, max: 2000, count: 60.5}"),
              match=r"kp_per_m.*count|count.*integer")
    eval_case("pd_grid_without_count", to_grid, match=r"kp_per_m.*count.*missing|count")
    eval_case("pd_optimizer_with_count", sub(r"kp_per_m: \{min: 5, max: 2000\}",
                                             "kp_per_m: {min: 5, max: 2000, count: 60}"),
              match=r"kp_per_m.count.*method")
    eval_case("pd_method_unknown", sub(r"method: optimizer", "method: bisection"),
              match=r"method.*bisection|bisection")
    eval_case("pd_min_above_max", sub(r"kp_per_m: \{min: 5, max: 2000",
                                      "kp_per_m: {min: 5000, max: 2000"),
              match=r"kp_per_m")
    eval_case("pd_min_nan", sub(r"kp_per_m: \{min: 5,", "kp_per_m: {min: .nan,"),
              match=r"kp_per_m")
    eval_case("pd_unknown_key", sub(r"^(    target_settling_s: 0.4)", r"\1\n    ki: 3"),
              match=r"\bki\b")
    eval_case("design_alpha_negative", sub(r"alpha_s: 0.02, beta_s: 0.2, r: 1.0, q: 1000\}",
                                           "alpha_s: -0.02, beta_s: 0.2, r: 1.0, q: 1000}"),
              match=r"alpha_s")
    eval_case("design_q_nan", sub(r"r: 1.0, q: 1000\}", "r: 1.0, q: .nan}"), match=r"\bq\b")
    eval_case("design_missing_r", sub(r"beta_s: 0.2, r: 1.0, q: 1000\}", "beta_s: 0.2, q: 1000}"),
              match=r"\br\b.*missing")
    eval_case("design_unknown_key", sub(r"r: 1.0, q: 1000\}", "r: 1.0, q: 1000, gamma: 1}"),
              match=r"gamma")
    eval_case("design_duplicate_name", sub(r"^(  - \{name: paper_table2, .*)$", r"\1\n\1"),
              match=r"name")
    eval_case("designs_mapping", sub(r"^designs:\n  - ", "designs:\n  "), match=r"designs")
    eval_case("disturbances_section", add("disturbances: {frequency_rad_s: 1e6}\n"),
              match=r"disturbances")
    eval_case("overrides_missing", sub(r"^parameters_file: \S+", "parameters_file: none.yaml"),
              match=r"no such file", file="none.yaml")
    eval_case("overrides_directory", sub(r"^parameters_file: \S+", "parameters_file: configs"),
              match=r"directory", file="configs")
    eval_case("design_model_unknown", sub(r"^design_model: rounded", "design_model: squared"),
              match=r"squared")
    eval_case("problem_missing", sub(r"^problem: .*$", "problem: problems/absent"),
              match=r"problem directory|no such", file="problems/absent")
    eval_case("note_template_missing", sub(r"^note_template: .*$", "note_template: none.md"),
              match=r"no such file", file="none.md")
    eval_case("key_is_sequence", add("[pd]: 1\n"), match=r"key")
    eval_case("output_dot", sub(r"^output_directory: .*$", "output_directory: ."),
              match=r"output_directory|'\.'")
    eval_case("output_configs", sub(r"^output_directory: .*$", "output_directory: configs"),
              match=r"output_directory|configs")
    case("evaluate_output_flag_configs", E + ["--output", "configs"], file="configs",
         match=r"--output|configs")
    case("evaluate_output_flag_input_file", E + ["--output", MODEL], file=MODEL,
         match=r"--output|model.yaml")
    case("evaluate_overrides_1e308", E,
         [Edit(CALIBRATED, sub(r"K_belt: [0-9.e+]+", "K_belt: 1e308"))], None, r"K_belt")
    case("evaluate_overrides_unknown", E,
         [Edit(CALIBRATED, sub(r"K_belt: ([0-9.e+]+)", r"K_beltt: \1"))], CALIBRATED,
         r"K_beltt")
    case("evaluate_empty", E, [Text(EVAL, "")], EVAL, r"expected")
    case("evaluate_binary", E, [Text(EVAL, BINARY)], EVAL, r"NUL|binary|YAML")
    case("evaluate_huge", E, [Huge(EVAL, 2)], EVAL, r"at most 1 MiB")
    case("evaluate_directory", E, [Directory(EVAL)], EVAL, r"directory")
    case("evaluate_missing", E, [Remove(EVAL)], EVAL, r"no such file")
    case("evaluate_bom_crlf_bad_key", E, [Edit(EVAL, add("outputs: x\n"), crlf(), bom())], EVAL,
         r":\d+: 'outputs'")
    # --designs CSV
    ED = E + ["--designs", DESIGNS]
    dh = shipped(DESIGNS).splitlines()[0].split(",")  # name, alpha(_s), beta(_s), r, q
    H = ",".join(dh)
    def row(*cells):
        return ",".join(str(c) for c in cells) + "\n"
    def designs_case(name, content, match, file=DESIGNS):
        case("evaluate_designs_" + name, ED, [Text(DESIGNS, content)], file, match)
    designs_case("empty", "", r"header|expected")
    designs_case("header_only", H + "\n", r"at least one design")
    designs_case("unknown_column", H + ",gamma\n" + row("a", 0.02, 0.2, 1, 1000, 3), r"gamma")
    designs_case("missing_column", ",".join(dh[:4]) + "\n" + row("a", 0.02, 0.2, 1), r"\bq\b")
    designs_case("nan", H + "\n" + row("a", 0.02, "nan", 1, 1000), rf"line 2.*{dh[2]}")
    designs_case("inf", H + "\n" + row("a", 0.02, "inf", 1, 1000), rf"line 2.*{dh[2]}")
    designs_case("negative", H + "\n" + row("a", -0.02, 0.2, 1, 1000), rf"line 2.*{dh[1]}")
    designs_case("text", H + "\n" + row("a", "fast", 0.2, 1, 1000), rf"line 2.*{dh[1]}")
    designs_case("short_row", H + "\n" + row("a", 0.02, 0.2), r"line 2")
    case("evaluate_designs_long_row", ED, [Text(DESIGNS, H + "\n" + row("a", 0.02, 0.2, 1, 1000, 7, 8))],
         DESIGNS, r"line 2")
    case("evaluate_designs_duplicate_column", ED,
         [Text(DESIGNS, H + ",q\n" + row("a", 0.02, 0.2, 1, 1000, 10))], DESIGNS, r"\bq\b")
    case("evaluate_designs_duplicate_name", ED,
         [Text(DESIGNS, H + "\n" + row("a", 0.02, 0.2, 1, 1000) + row("a", 0.02, 0.2, 1, 10))],
         DESIGNS, r"line 3|duplicate|name")
    designs_case("bom_bad_row", "\ufeff" + H + "\n" + row("a", 0.02, 0.2, 1, 1000) +
                 row("b", 0.02, "x", 1, 1), rf"line 3.*{dh[2]}")
    designs_case("crlf_bad_row", (H + "\n" + row("a", 0.02, 0.2, 1, 1000) +
                                  row("b", 0.02, "x", 1, 1)).replace("\n", "\r\n"),
                 rf"line 3.*{dh[2]}")
    designs_case("binary", BINARY, r"NUL|binary")
    designs_case("long_cell", H + "\n" + row("a", 0.02, "9" * 5000 + "x", 1, 1000),
                 r"line 2.*\u2026")
    case("evaluate_designs_missing", ED, [Remove(DESIGNS)], DESIGNS, r"no such file")
    case("evaluate_designs_directory", ED, [Directory(DESIGNS)], DESIGNS, r"directory")
    case("evaluate_designs_huge", ED,
         [Huge(DESIGNS, 65, row("a", 0.02, 0.2, 1, 1000))], DESIGNS, r"at most 64 MiB")

    # =========================== frlq identify ===================================================
    I = ["identify", IDENT]
    def ident_case(name, *ops, match, xfail=None, file=IDENT):
        case("identify_" + name, I, [Edit(IDENT, *ops)], file, match, xfail=xfail)

    ident_case("unknown_key", add("fitt: {}\n"), match=r"fitt")
    ident_case("duplicate_key", add("problem: problems/iibm_axis1\n"), match=r"problem.*duplicate")
    ident_case("duplicate_free_parameter", sub(r"^(  b_f: .*)$", r"\1\n  b_f: {lower: 1, upper: 2}"),
               match=r"b_f.*duplicate")
    ident_case("free_parameter_unknown", sub(r"^  b_f: \{", "  b_ff: {"),
               match=r"free_parameters.b_ff")
    ident_case("measured_output_unknown", sub(r"^measured_output: .*$",
                                              "measured_output: motor_angle"),
               match=r"measured_output.*motor_angle")
    ident_case("missing_data", sub(r"^data:\n  file: .*\n", "data:\n"), match=r"data.file|file")
    ident_case("data_file_missing", sub(r"^  file: .*$", "  file: problems/none.csv"),
               match=r"no such file", file="problems/none.csv")
    ident_case("data_file_directory", sub(r"^  file: .*$", "  file: problems"),
               match=r"directory", file="problems")
    ident_case("data_unit_unknown", sub(r"frequency_unit: hz", "frequency_unit: rpm"),
               match=r"rpm")
    ident_case("data_column_absent", sub(r"magnitude_column: magnitude_db",
                                         "magnitude_column: gain"), match=r"gain", file=CSV)
    ident_case("lower_above_upper", sub(r"b_f: \{lower: 0.1, upper: 1000.0",
                                        "b_f: {lower: 2000.0, upper: 1000.0"), match=r"b_f")
    ident_case("initial_outside", sub(r"amplifier_gain: \{initial: 10.0,",
                                      "amplifier_gain: {initial: 1.0e6,"),
               match=r"amplifier_gain")
    ident_case("bound_nan", sub(r"b_f: \{lower: 0.1,", "b_f: {lower: .nan,"), match=r"b_f")
    ident_case("scale_unknown", sub(r"b_f: \{lower: 0.1, upper: 1000.0, scale: log\}",
                                    "b_f: {lower: 0.1, upper: 1000.0, scale: exp}"),
               match=r"exp")
    ident_case("starts_zero", sub(r"^  starts: \d+", "  starts: 0"), match=r"starts")
    ident_case("starts_huge", sub(r"^  starts: \d+", "  starts: 1e15"), match=r"starts")
    ident_case("seed_negative", sub(r"^  seed: 1", "  seed: -1"), match=r"seed")
    ident_case("loss_unknown", sub(r"^  loss: none", "  loss: cauchyish"), match=r"cauchyish")
    ident_case("residual_unknown", sub(r"residual: log_magnitude_phase", "residual: squared"),
               match=r"squared")
    ident_case("prior_negative", sub(r"prior_weight: 0.01", "prior_weight: -1"),
               match=r"prior_weight")
    ident_case("calibration_unknown", sub(r"unidentifiable: initial", "unidentifiable: guess"),
               match=r"guess")
    ident_case("free_parameters_sequence", sub(r"^free_parameters:\n", "free_parameters: [b_f]\nold:\n"),
               match=r"free_parameters|old")
    ident_case("key_is_sequence", add("[fit]: 1\n"), match=r"key")
    ident_case("output_directory_dot", sub(r"^output_directory: .*$", "output_directory: ."),
               match=r"output_directory|'\.'")
    case("identify_empty", I, [Text(IDENT, "")], IDENT, r"expected")
    case("identify_binary", I, [Text(IDENT, BINARY)], IDENT, r"NUL|binary|YAML")
    case("identify_huge", I, [Huge(IDENT, 2)], IDENT, r"at most 1 MiB")
    case("identify_directory", I, [Directory(IDENT)], IDENT, r"directory")
    case("identify_missing", I, [Remove(IDENT)], IDENT, r"no such file")
    case("identify_bom_crlf_bad_key", I, [Edit(IDENT, add("fitt: {}\n"), crlf(), bom())], IDENT,
         r":\d+: 'fitt'")
    # The frequency-response CSV
    header = "frequency_hz,magnitude_db,phase_deg\n"
    rows = [f"{0.1 * (1.05 ** k):.6g},{-20 - k * 0.3:.4g},{-91 - k * 0.5:.4g}\n" for k in range(80)]
    good = header + "".join(rows)
    def csv_case(name, content, match):
        case("identify_csv_" + name, I, [Text(CSV, content)], CSV, match)
    csv_case("nan_row", header + "".join(rows[:10]) + "0.3,nan,-95\n" + "".join(rows[11:]),
             r"line 12.*magnitude_db.*finite")
    csv_case("inf_row", header + "".join(rows[:10]) + "0.3,-30,inf\n" + "".join(rows[11:]),
             r"line 12.*phase_deg")
    csv_case("unsorted", header + rows[1] + rows[0] + "".join(rows[2:]),
             r"line 3.*increasing")
    csv_case("duplicate_frequency", header + rows[0] + rows[0] + "".join(rows[1:]),
             r"line 3.*distinct|duplicate")
    csv_case("too_few_points", header + "".join(rows[:2]), r"at least|more residuals")
    csv_case("missing_column", "frequency_hz,magnitude_db\n" + "".join(
        r.rsplit(",", 1)[0] + "\n" for r in rows), r"phase")
    csv_case("wrong_field_count", header + "".join(rows[:5]) + "0.2,-20\n" + "".join(rows[6:]),
             r"line 7.*fields")
    csv_case("extra_field", header + "".join(rows[:5]) + "0.2,-20,-90,5\n" + "".join(rows[6:]),
             r"line 7.*fields")
    csv_case("empty", "", r"header|empty|expected")
    csv_case("header_only", header, r"at least")
    csv_case("comments_only", "# nothing\n# here\n", r"header|empty")
    csv_case("text_number", header + "".join(rows[:3]) + "0.2,loud,-90\n" + "".join(rows[4:]),
             r"line 5.*loud")
    csv_case("negative_frequency", header + "-0.1,-20,-91\n" + "".join(rows[1:]),
             r"line 2.*frequency")
    csv_case("zero_frequency", header + "0,-20,-91\n" + "".join(rows[1:]), r"line 2.*frequency")
    csv_case("phase_radians_declared_deg", header + "".join(
        f"{0.1 * (1.05 ** k):.6g},{-20 - k * 0.3:.4g},{-1.6 - k * 0.001:.4g}\n" for k in range(80)),
        r"phase")
    csv_case("bom_nan_row", "\ufeff" + header + "".join(rows[:10]) + "0.3,nan,-95\n" +
             "".join(rows[11:]), r"line 12.*magnitude_db")
    csv_case("crlf_nan_row", (header + "".join(rows[:10]) + "0.3,nan,-95\n" +
                              "".join(rows[11:])).replace("\n", "\r\n"),
             r"line 12.*magnitude_db")
    csv_case("binary", BINARY, r"NUL|binary")
    csv_case("long_line", header + "".join(rows[:3]) + "0.2," + "7" * 100000 + "x,-90\n" +
             "".join(rows[4:]), r"line 5.*\u2026")
    case("identify_csv_huge", I, [Huge(CSV, 65, rows[0])], CSV, r"at most 64 MiB")
    case("identify_csv_directory", I, [Directory(CSV)], CSV, r"directory")
    case("identify_csv_missing", I, [Remove(CSV)], CSV, r"no such file")
    case("identify_model_bad_key", I, [Edit(MODEL, sub(r"^parameters:", "parameterz:"))], MODEL,
         r"parameterz")

    # =========================== frlq run ========================================================
    R = ["run", PROBLEM]
    def run_case(name, *ops, match, xfail=None, file=RUN):
        case("run_" + name, R, [Edit(RUN, *ops)], file, match, xfail=xfail)

    run_case("unknown_key", add("reportt: x\n"), match=r"reportt")
    run_case("duplicate_key", add("identify: configs/identify_iibm.yaml\n"),
             match=r"identify.*duplicate")
    run_case("missing_tune", drop(r"^tune:|^  - configs/tune"), match=r"tune")
    run_case("labels_mismatch", drop(r"^  - tuned PD$"), match=r"labels")
    run_case("reference_design_unknown_key", sub(r"^     alpha_s: 0.02,", "     alpha_z: 0.02,"),
             match=r"alpha_z")
    run_case("reference_design_nan", sub(r"q: 1000.0\}", "q: .nan}"), match=r"\bq\b")
    run_case("acceptance_negative", sub(r"rms_magnitude_error_db_max: 1.0",
                                        "rms_magnitude_error_db_max: -1.0"),
             match=r"rms_magnitude_error_db_max")
    run_case("tune_is_scalar", sub(r"^tune:\n  - configs/tune_iibm_frlq.yaml\n  - configs/tune_iibm_frlq_peak.yaml\n  - configs/tune_iibm_pd.yaml\n",
                                   "tune: configs/tune_iibm_frlq.yaml\n"), match=r"tune")
    run_case("identify_config_missing", sub(r"^identify: .*$", "identify: configs/none.yaml"),
             match=r"no such file", file="configs/none.yaml")
    run_case("second_tune_missing", sub(r"  - configs/tune_iibm_frlq_peak.yaml",
                                        "  - configs/tune_none.yaml"),
             match=r"no such file", file="configs/tune_none.yaml")
    case("run_second_tune_bad_key", R, [Edit(PEAK, add("objectiv: x\n"))], PEAK, r"objectiv\b")
    case("run_identify_bad_key", R, [Edit(IDENT, add("fitt: {}\n"))], IDENT, r"fitt")
    case("run_identify_csv_nan", R,
         [Text(CSV, header + "".join(rows[:10]) + "0.3,nan,-95\n" + "".join(rows[11:]))], CSV,
         r"line 12")
    case("run_config_missing", R + ["--config", "configs/none.yaml"], file="configs/none.yaml",
         match=r"exist|no such|run config")
    case("run_config_directory", R + ["--config", "configs"], file="configs", match=r"directory")
    case("run_config_empty", R, [Text(RUN, "")], RUN, r"expected")
    case("run_config_bom_crlf_bad_key", R, [Edit(RUN, add("reportt: x\n"), crlf(), bom())], RUN,
         r":\d+: 'reportt'")
    case("run_problem_missing", ["run", "problems/none"], file="problems/none",
         match=r"exist|no such|run config")
    # A name over the OS limit (255 bytes): std::filesystem's throwing overloads raised
    # filesystem_error ("File name too long"), exit 3; found by the batch_file fuzzer.
    case("run_problem_name_too_long", ["run", "x" * 300], file=None,
         match=r"configs/run_x+.*run config")
    case("run_output_results_root", R,
         [Edit(RUN, sub(r"^output_directory: .*$", "output_directory: results"))], RUN,
         r"output_directory|results")

    # =========================== frlq batch ======================================================
    B = ["batch", BATCH]
    def batch_case(name, *ops, match, xfail=None):
        case("batch_" + name, B, [Edit(BATCH, *ops)], BATCH, match, xfail=xfail)

    batch_case("unknown_key", add("parallel: 3\n"), match=r"parallel")
    batch_case("base_config_name_too_long",
               sub(r"configs/tune_iibm_frlq_peak.yaml", "configs/" + "y" * 300 + ".yaml"),
               match=r"base_config.*existing config file.*File name too long")
    batch_case("duplicate_key", add("kind: evaluate\n"), match=r"kind.*duplicate")
    batch_case("duplicate_sweep_key", sub(r"^(  optimizer.seed: \[1, 2\])$", r"\1\n  optimizer.seed: [3]"),
               match=r"optimizer.seed.*duplicate")
    batch_case("kind_unknown", sub(r"^kind: tune", "kind: dance"), match=r"dance")
    batch_case("missing_kind", drop(r"^kind:"), match=r"kind")
    batch_case("missing_output_directory", drop(r"^output_directory:"), match=r"output_directory")
    batch_case("base_config_missing", sub(r"\[configs/tune_iibm_frlq.yaml, ",
                                          "[configs/tune_none.yaml, "),
               match=r"configs/tune_none.yaml")
    batch_case("base_config_is_batch", sub(r"\[configs/tune_iibm_frlq.yaml, ",
                                           "[configs/batch_stroke_sweep.yaml, "),
               match=r"batch_stroke_sweep|base_config")
    batch_case("base_config_directory", sub(r"\[configs/tune_iibm_frlq.yaml, ", "[configs, "),
               match=r"directory|base_config")
    batch_case("sweep_path_typo", sub(r"models.sweep.carriage_offset_m:",
                                      "models.sweep.carriage_offset_mm:"),
               match=r"carriage_offset_mm")
    batch_case("sweep_path_typo_top", sub(r"optimizer.seed:", "optimiser.seed:"),
               match=r"optimiser")
    batch_case("sweep_values_scalar", sub(r"optimizer.seed: \[1, 2\]", "optimizer.seed: 1"),
               match=r"optimizer.seed")
    batch_case("sweep_values_empty", sub(r"optimizer.seed: \[1, 2\]", "optimizer.seed: []"),
               match=r"optimizer.seed")
    batch_case("sweep_not_mapping", sub(r"^sweep:\n", "sweep: [a]\nold_sweep:\n"),
               match=r"sweep")
    batch_case("summary_pointer_bad", sub(r"tune_status: /status", "tune_status: status"),
               match=r"tune_status|pointer")
    batch_case("report_unknown_key", sub(r"group_by: base_config,\n     title: Settling",
                                         "group_by: base_config, colour: red,\n     title: Settling"),
               match=r"colour")
    batch_case("report_x_unknown", sub(r"\{x: models.sweep.carriage_offset_m, y: settling_time_s",
                                       "{x: models.nothing, y: settling_time_s"),
               match=r"models.nothing|x\b")
    batch_case("report_y_unknown", sub(r"y: settling_time_s, group_by",
                                       "y: settling_speed, group_by"),
               match=r"settling_speed")
    batch_case("batch_name_sequence", sub(r"^batch_name: .*$", "batch_name: [a, b]"),
               match=r"batch_name")
    batch_case("key_is_sequence", add("[kind]: tune\n"), match=r"key")
    batch_case("output_results_root", sub(r"^output_directory: .*$", "output_directory: results"),
               match=r"output_directory|results")
    batch_case("output_is_file", sub(r"^output_directory: .*$", f"output_directory: {CALIBRATED}"),
               match=r"output_directory|calibrated_parameters")
    batch_case("sweep_value_bad_for_config", sub(r"optimizer.seed: \[1, 2\]",
                                                 "optimizer.seed: [1, fish]"),
               match=r"seed|fish")
    case("batch_base_config_bad_key", B, [Edit(TUNE, add("objectiv: x\n"))], TUNE, r"objectiv\b")
    case("batch_jobs_fraction", B + ["--jobs", "1.5"], file=None, match=r"--jobs|jobs")
    case("batch_jobs_negative", B + ["--jobs", "-3"], file=None, match=r"--jobs|jobs")
    case("batch_jobs_text", B + ["--jobs", "many"], file=None, match=r"--jobs|jobs")
    case("batch_empty", B, [Text(BATCH, "")], BATCH, r"expected")
    case("batch_binary", B, [Text(BATCH, BINARY)], BATCH, r"NUL|binary|YAML")
    case("batch_huge", B, [Huge(BATCH, 2)], BATCH, r"at most 1 MiB")
    case("batch_directory", B, [Directory(BATCH)], BATCH, r"directory")
    case("batch_missing", B, [Remove(BATCH)], BATCH, r"no such file")
    case("batch_bom_crlf_bad_key", B, [Edit(BATCH, add("parallel: 3\n"), crlf(), bom())], BATCH,
         r":\d+: 'parallel'")
    case("batch_unknown_flag", B + ["--fast"], file=None, match=r"fast")

    # =========================== frlq excite =====================================================
    X = ["excite", EXCITE]
    def excite_case(name, *ops, match, xfail=None, file=EXCITE):
        case("excite_" + name, X, [Edit(EXCITE, *ops)], file, match, xfail=xfail)

    excite_case("unknown_key", add("speed: 3\n"), match=r"speed")
    excite_case("duplicate_key", add("periods: 7\n"), match=r"periods.*duplicate")
    excite_case("sample_rate_negative", sub(r"^sample_rate_hz: 1000", "sample_rate_hz: -5"),
                match=r"sample_rate_hz")
    excite_case("sample_rate_1e308", sub(r"^sample_rate_hz: 1000", "sample_rate_hz: 1e308"),
                match=r"sample_rate_hz|band_hz")
    excite_case("periods_fraction", sub(r"^periods: 6", "periods: 2.5"), match=r"periods")
    excite_case("amplitude_over_limit", sub(r"^amplitude_fraction: 0.3", "amplitude_fraction: 1.5"),
                match=r"amplitude_fraction")
    excite_case("signal_kind_unknown", sub(r"kind: multisine", "kind: noise"), match=r"noise")
    excite_case("band_reversed", sub(r"band_hz: \[0.2, 50\]", "band_hz: [50, 0.2]"),
                match=r"band_hz")
    excite_case("period_samples_huge", sub(r"period_samples: 8192", "period_samples: 1e12"),
                match=r"period_samples")
    excite_case("loop_unknown", sub(r"loop: closed", "loop: sideways"), match=r"sideways")
    excite_case("logged_output_unknown", sub(r"logged_outputs: \[carriage_position_m,",
                                             "logged_outputs: [nothing_m,"), match=r"nothing_m")
    excite_case("seed_fraction", sub(r"seed: 14", "seed: 1.5"), match=r"seed")
    excite_case("problem_missing", sub(r"^problem: .*$", "problem: problems/nothing_here"),
                match=r"problem directory", file="problems/nothing_here")
    excite_case("output_results_root", sub(r"^output_directory: .*$", "output_directory: results"),
                match=r"output_directory|results")
    excite_case("output_is_file", sub(r"^output_directory: .*$", f"output_directory: {CALIBRATED}"),
                match=r"output_directory|calibrated_parameters")
    case("excite_empty", X, [Text(EXCITE, "")], EXCITE, r"expected|empty")
    case("excite_binary", X, [Text(EXCITE, BINARY)], EXCITE, r"NUL|binary|YAML")
    case("excite_directory", X, [Directory(EXCITE)], EXCITE, r"directory")
    case("excite_missing", X, [Remove(EXCITE)], EXCITE, r"no such file")

    # =========================== frlq frf ========================================================
    F = ["frf", FRF]
    def frf_case(name, *ops, match, xfail=None, file=FRF):
        case("frf_" + name, F, [Edit(FRF, *ops)], file, match, xfail=xfail)

    frf_case("unknown_key", add("windoww: hann\n"), match=r"windoww")
    frf_case("duplicate_key", add("method: welch\n"), match=r"method.*duplicate")
    frf_case("method_unknown", sub(r"^method: periodic", "method: magic"), match=r"magic")
    frf_case("log_missing", sub(r"^logs: \[.*\]$", "logs: [results/nothing_here.csv]"),
             match=r"no such file", file="results/nothing_here.csv")
    frf_case("column_unknown", sub(r"^  output: motor_position_m", "  output: nope_m"),
             match=r"nope_m")
    frf_case("confidence_over_one", sub(r"^confidence_level: 0.95", "confidence_level: 1.5"),
             match=r"confidence_level")
    frf_case("output_results_root", sub(r"^output_directory: .*$", "output_directory: results"),
             match=r"output_directory|results")
    case("frf_empty", F, [Text(FRF, "")], FRF, r"expected|empty")
    case("frf_directory", F, [Directory(FRF)], FRF, r"directory")
    case("frf_missing", F, [Remove(FRF)], FRF, r"no such file")

    # =========================== frlq export =====================================================
    case("export_format_unknown", ["export", TUNED, "--format", "pdf"], file=None,
         match=r"pdf|format")
    case("export_result_missing", ["export", "results/nothing_here"], file=None,
         match=r"nothing_here")
    case("export_result_is_file", ["export", CALIBRATED], file=None,
         match=r"calibrated_parameters")
    case("export_word_length_bad", ["export", TUNED, "--word-length", "3"], file=None,
         match=r"word")
    case("export_anti_windup_unknown", ["export", TUNED, "--anti-windup", "magic"], file=None,
         match=r"magic|anti")
    case("export_output_inputs", ["export", TUNED, "--output", "configs"], file=None,
         match=r"output|configs")
    case("export_controller_corrupt", ["export", TUNED],
         [Text(TUNED + "/controller.json", "{")], TUNED + "/controller.json", r"controller.json")

    # =========================== frlq report =====================================================
    IDENTIFIED = "results/identify_iibm"
    EVALUATED = "results/paper_reproduction"
    case("report_no_folders", ["report"], file=None, match=r"dirs|required")
    case("report_unknown_flag", ["report", TUNED, "--bogus"], file=None, match=r"bogus")
    case("report_dir_missing", ["report", "results/nothing_here"], file=None,
         match=r"nothing_here.*does not exist")
    case("report_dir_is_file", ["report", CALIBRATED], file=None,
         match=r"calibrated_parameters.*not a folder")
    case("report_dir_not_a_result", ["report", "configs"], file=None,
         match=r"configs.*result folders")
    case("report_dir_other_kind", ["report", "results/frf_iibm_closed_loop"], file=None,
         match=r"frf_iibm_closed_loop.*frf, excite and export")
    case("report_dir_twice", ["report", TUNED, TUNED + "/"], file=None, match=r"once")
    case("report_second_dir_missing", ["report", TUNED, "results/nothing_here"], file=None,
         match=r"nothing_here")
    case("report_result_corrupt", ["report", TUNED], [Text(TUNED + "/result.json", "{")],
         TUNED + "/result.json", r"valid JSON")
    case("report_result_binary", ["report", TUNED], [Text(TUNED + "/result.json", BINARY)],
         TUNED + "/result.json", r"valid JSON")
    case("report_result_not_object", ["report", TUNED], [Text(TUNED + "/result.json", "[1, 2]")],
         TUNED + "/result.json", r"object")
    case("report_result_schema_unknown", ["report", TUNED],
         [Edit(TUNED + "/result.json", sub(r'"schema": "frlq.tuning_result"',
                                           '"schema": "frlq.something_else"'))],
         TUNED + "/result.json", r"schema.*frlq.something_else")
    case("report_fit_key_missing", ["report", IDENTIFIED],
         [Edit(IDENTIFIED + "/fit.json", sub(r'^  "parameters": \[', '  "parameterz": ['))],
         IDENTIFIED + "/fit.json", r"parameters")
    case("report_evaluate_models_not_object", ["report", EVALUATED],
         [Edit(EVALUATED + "/result.json", sub(r'^  "models": \{', '  "models": 3, "was": {'))],
         EVALUATED + "/result.json", r"models.*object")
    case("report_output_is_input", ["report", TUNED, "--output", TUNED], file=None,
         match=r"--output.*other than the result folders")
    case("report_output_other_result", ["report", TUNED, "--output", IDENTIFIED], file=None,
         match=r"--output.*another command's result")
    case("report_output_configs", ["report", TUNED, "--output", "configs"], file=None,
         match=r"--output.*configs")
    case("report_output_results_root", ["report", TUNED, "--output", "results"], file=None,
         match=r"--output.*results")
    case("report_output_dot", ["report", TUNED, "--output", "."], file=None,
         match=r"--output")
    case("report_output_file", ["report", TUNED, "--output", CALIBRATED], file=None,
         match=r"--output.*calibrated_parameters")
    return out
