// Workload BIF with Boost.Odeint, for benches/peers/run.sh.
//
// Eq 17: y'' + g y' + a1 y + a2 y^3 + d = F cos(W t), g 0.05, a1 0.1, a2 0.5, d 0.01, F 0.5;
// N values W_i = 0.2 + 1.8 i/(N-1) (N = 1: W = --omega); from rest; P_t transient + P_r
// recorded periods; Poincare points at t_n = n 2pi/W.
//   rk4     runge_kutta4, h = T/steps, integrate_n_steps (time by index), sample every
//           `steps` steps (step-aligned stroboscope)
//   dopri5  make_dense_output(atol, rtol, runge_kutta_dopri5), integrate_times at t_n
//   rkf78   make_controlled(atol, rtol, runge_kutta_fehlberg78), integrate_times (reference)
// Prints "RESULT tool=boost ... cpu_s=... steps=..."; --dump FILE writes the Poincare points
// "y y'" of the grid point nearest --omega (default 1.8).
#include <boost/numeric/odeint.hpp>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

using state = std::array<double, 2>;
namespace odeint = boost::numeric::odeint;

struct Duffing {
  double w;
  void operator()(const state &x, state &dx, double t) const {
    const double g = 0.05, a1 = 0.1, a2 = 0.5, d = 0.01, F = 0.5;
    dx[0] = x[1];
    dx[1] = F * std::cos(w * t) - (g * x[1] + x[0] * (a1 + a2 * x[0] * x[0]) + d);
  }
};

int main(int argc, char **argv) {
  std::string method = "rk4", dump;
  int n = 1000, transient = 500, record = 200, steps = 200;
  double tol = 1e-9, omega = 1.8;
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string a = argv[i];
    const char *v = argv[i + 1];
    if (a == "--method") method = v;
    else if (a == "--n") n = std::atoi(v);
    else if (a == "--transient") transient = std::atoi(v);
    else if (a == "--record") record = std::atoi(v);
    else if (a == "--steps") steps = std::atoi(v);
    else if (a == "--tol") tol = std::atof(v);
    else if (a == "--omega") omega = std::atof(v);
    else if (a == "--dump") dump = v;
    else { std::fprintf(stderr, "unknown option %s\n", argv[i]); return 2; }
  }
  const double pi2 = 2.0 * std::acos(-1.0);
  std::vector<double> ws(n);
  for (int i = 0; i < n; ++i) ws[i] = n == 1 ? omega : 0.2 + 1.8 * i / double(n - 1);
  int idump = 0;
  for (int i = 0; i < n; ++i)
    if (std::fabs(ws[i] - omega) < std::fabs(ws[idump] - omega)) idump = i;
  std::vector<state> pdump;
  unsigned long long total_steps = 0;
  double sink = 0.0;
  const int total = transient + record;
  std::clock_t c0 = std::clock();
  for (int i = 0; i < n; ++i) {
    Duffing sys{ws[i]};
    const double T = pi2 / ws[i];
    state x = {0.0, 0.0};
    std::vector<state> pts;
    pts.reserve(record);
    if (method == "rk4") {
      odeint::runge_kutta4<state> st;
      const double h = T / steps;
      unsigned long long k = 0;
      auto obs = [&](const state &s, double) {
        if (k % steps == 0 && k / steps > (unsigned long long)transient) pts.push_back(s);
        ++k;
      };
      odeint::integrate_n_steps(st, sys, x, 0.0, h, (size_t)steps * total, obs);
      total_steps += (unsigned long long)steps * total;
    } else {
      std::vector<double> times;
      times.push_back(0.0);
      for (int m = transient + 1; m <= total; ++m) times.push_back(m * T);
      auto obs = [&](const state &s, double t) {
        if (t > 0.0) pts.push_back(s);
      };
      size_t taken;
      if (method == "dopri5") {
        auto st = odeint::make_dense_output(tol, tol, odeint::runge_kutta_dopri5<state>());
        taken = odeint::integrate_times(st, sys, x, times.begin(), times.end(), T / 100.0, obs);
      } else {
        auto st = odeint::make_controlled(tol, tol, odeint::runge_kutta_fehlberg78<state>());
        taken = odeint::integrate_times(st, sys, x, times.begin(), times.end(), T / 100.0, obs);
      }
      total_steps += taken;
    }
    sink += pts.back()[0];
    if (i == idump) pdump = pts;
  }
  double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("RESULT tool=boost method=%s n=%d steps=%llu cpu_s=%.4f ns_per_step=%.3f sink=%.6f\n",
              method.c_str(), n, total_steps, cpu, cpu * 1e9 / double(total_steps), sink);
  if (!dump.empty()) {
    FILE *f = std::fopen(dump.c_str(), "w");
    if (!f) { std::perror("dump"); return 2; }
    for (auto &p : pdump) std::fprintf(f, "%.17e %.17e\n", p[0], p[1]);
    std::fclose(f);
  }
  return 0;
}
