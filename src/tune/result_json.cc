#include "tune/result_json.h"

#include <cmath>

namespace frlq {

using nlohmann::json;

namespace {
json Matrix(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(JsonNumber(m(i, j)));
    rows.push_back(row);
  }
  return rows;
}
}  // namespace

json ToJson(const StateSpace& s) {
  return json{{"A", Matrix(s.A)},
              {"B", Matrix(s.B)},
              {"C", Matrix(s.C)},
              {"D", Matrix(s.D)},
              {"sample_time_s", s.sample_time_s},
              {"state_names", s.state_names},
              {"input_names", s.input_names},
              {"output_names", s.output_names}};
}

json ToJson(const OptimizationSummary& s) {
  json starts = json::array();
  for (const StartResult& r : s.starts) {
    starts.push_back({{"start", r.start_index},
                      {"seed", r.seed},
                      {"objective", JsonNumber(r.objective)},
                      {"max_constraint_violation", JsonNumber(r.max_constraint_violation)},
                      {"feasible", r.feasible},
                      {"termination", ToString(r.termination)},
                      {"message", r.message},
                      {"x", std::vector<double>(r.x.data(), r.x.data() + r.x.size())},
                      {"backend_status", r.backend_status.name},
                      {"evaluations", r.evaluations},
                      {"wall_time_s", r.wall_time_s}});
  }
  return json{{"backend", s.backend},
              {"algorithm", s.algorithm},
              {"termination", ToString(s.termination)},
              {"message", s.message},
              {"backend_status",
               {{"code", s.backend_status.code},
                {"name", s.backend_status.name},
                {"message", s.backend_status.message}}},
              {"best_objective", JsonNumber(s.objective)},
              {"max_constraint_violation", JsonNumber(s.max_constraint_violation)},
              {"feasible", s.feasible},
              {"evaluations", s.num_evaluations},
              {"gradient_evaluations", s.num_gradient_evaluations},
              {"iterations", s.num_iterations},
              {"wall_time_s", s.wall_time_s},
              {"best_start", s.best_start},
              // Agreement of the starts (issue 10 item 4): starts converged on the backend's
              // x/f test, and the largest distance of another feasible start's optimum from the
              // best one (max-norm in the optimizer's [0, 1] coordinates; relative objective).
              {"num_converged_starts", s.num_converged_starts},
              {"num_replacement_starts", s.num_replacement_starts},
              {"start_spread_x", JsonNumber(s.start_spread)},
              {"start_spread_objective_fraction", JsonNumber(s.start_objective_spread)},
              {"starts", starts}};
}

}  // namespace frlq
