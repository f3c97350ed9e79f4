#pragma once
// A thin owner of a SUNDIALS CVODE (BDF, dense Newton) solver for a small ODE y' = f(t, y).
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace fjr {

struct CvodeOptions {
  double rtol = 1e-10;
  double atol = 1e-12;
  long max_steps = 1'000'000;
};

class CvodeSolver {
 public:
  using Rhs = std::function<void(double t, const double* y, double* dy)>;
  CvodeSolver(int n, Rhs f, double t0, const std::vector<double>& y0, CvodeOptions opt = {});
  ~CvodeSolver();
  CvodeSolver(const CvodeSolver&) = delete;
  CvodeSolver& operator=(const CvodeSolver&) = delete;
  // Integrates to t_out without stepping past t_stop (>= t_out); returns false on failure.
  bool advance(double t_out, double t_stop);
  // Restarts at the current (t, y) after a discontinuity of the right-hand side.
  void restart();
  // After a failed advance(): CVODE's flag name and code and the time reached, e.g.
  // "CVODE failed: CV_TOO_MUCH_WORK (-1) at t = 0.25 s"; empty while nothing failed.
  const std::string& failure() const { return failure_; }
  const std::vector<double>& y() const { return y_; }
  double t() const { return t_; }
  long steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<double> y_;
  double t_;
  std::string failure_;
};

}  // namespace fjr
