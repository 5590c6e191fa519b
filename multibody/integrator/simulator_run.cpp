// One run of the simulator: the initial values, IDAS's steps with the
// outputs sampled between them, the singularity monitor's stops, and in
// dynamic analysis the passage through singular configurations in the
// damped form.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <idas/idas.h>
#include <nvector/nvector_serial.h>

#include "mechsynth/multibody/dae/dof.hpp"
#include "mechsynth/multibody/integrator/fast_nvector.hpp"
#include "mechsynth/multibody/integrator/simulator_impl.hpp"

namespace mechsynth::multibody {

void Simulator::Impl::loadSensitivityEnd(double tn) {
  double t_n = 0.0, cj = 0.0;
  N_Vector *s_pred_v = nullptr, *sp_pred_v = nullptr, *s_n_v = nullptr, *sp_n_v = nullptr;
  void* user = nullptr;
  check(IDAGetNonlinearSystemDataSens(ida, &t_n, &s_pred_v, &sp_pred_v, &s_n_v, &sp_n_v, &cj, &user),
        "IDAGetNonlinearSystemDataSens");
  const size_t ns = sens.size();
  s_n.resize(ns), s_pred.resize(ns), sp_pred.resize(ns);
  for (size_t i = 0; i < ns; ++i)
    s_n[i] = serialData(s_n_v[i]), s_pred[i] = serialData(s_pred_v[i]), sp_pred[i] = serialData(sp_pred_v[i]);
  sampler.sensitivityEnd(tn, s_n.data(), s_pred.data(), sp_pred.data(), cj);
}

void Simulator::Impl::fillCounters(SimulationSummary& s) {
  s.rtol = opt.rtol;
  s.atol_length = opt.atol;
  s.atol_angle = opt.atol / model.lengthScale();
  long v = 0;
  IDAGetNumSteps(ida, &v), s.steps += v;
  IDAGetNumResEvals(ida, &v), s.residual_evals += v;
  IDAGetNumJacEvals(ida, &v), s.jacobian_evals += v;
  IDAGetNumLinSolvSetups(ida, &v), s.linear_setups += v;
  IDAGetNumNonlinSolvIters(ida, &v), s.newton_iterations += v;
  IDAGetNumNonlinSolvConvFails(ida, &v), s.newton_failures += v;
  IDAGetNumErrTestFails(ida, &v), s.error_test_failures += v;
  int k = 0;
  IDAGetLastOrder(ida, &k), s.last_order = k;
  if (!sens.empty()) {
    IDAGetSensNumNonlinSolvIters(ida, &v), s.sens_newton_iterations += v;
    IDAGetSensNumResEvals(ida, &v), s.sens_residual_evals += v;
  }
}

void Simulator::Impl::switchForm(DynamicForm form, double t, SimulationSummary& sum, double next_stop) {
  fillCounters(sum);
  double h = 0.0;
  check(IDAGetLastStep(ida, &h), "IDAGetLastStep");
  int used = 0;  // 0: no step since the last (re)initialisation, whose values y and yp still hold
  check(IDAGetLastOrder(ida, &used), "IDAGetLastOrder");
  if (used > 0) {
    check(IDAGetDky(ida, t, 0, y), "IDAGetDky");
    check(IDAGetDky(ida, t, 1, yp), "IDAGetDky");
  }
  eq.changeLayout(form, serialData(y), serialData(yp));
  if (!sens.empty() && used > 0) {
    check(IDAGetSensDky(ida, t, 0, yS), "IDAGetSensDky");
    check(IDAGetSensDky(ida, t, 1, ypS), "IDAGetSensDky");
  }
  for (size_t k = 0; k < sens.size(); ++k) eq.changeLayout(form, serialData(yS[k]), serialData(ypS[k]));
  if (form == DynamicForm::Ggl) {
    std::vector<double*> sv(sens.size());
    for (size_t k = 0; k < sens.size(); ++k) sv[k] = serialData(yS[k]);
    eq.projectDynamicState(data, t, data.damping, serialData(y), static_cast<int>(sv.size()), sv.data());
    std::copy_n(serialData(y) + eq.nq(), eq.nq(), serialData(yp));  // q' = v
    for (size_t k = 0; k < sens.size(); ++k) std::copy_n(sv[k] + eq.nq(), eq.nq(), serialData(ypS[k]));
  }
  if (form == DynamicForm::Damped) {
    // delta: 1e-10 of the largest diagonal of Phi_q M^-1 Phi_q^T, so that
    // the multipliers change by 1e-10 of themselves where Phi_q is regular;
    // w: the drift's time constant a tenth of the span.
    data.damping = kDampingFraction * eq.constraintCompliance(data, serialData(y));
    data.baumgarte = 10.0 / (times.back() - times.front());
  }
  useForm(form);
  check(IDAReInit(ida, t, y, yp), "IDAReInit");
  check(IDASetInitStep(ida, std::abs(h)), "IDASetInitStep");
  check(IDASetMinStep(ida, floored ? min_step : 1e-6 * min_step), "IDASetMinStep");
  check(IDASetStopTime(ida, next_stop), "IDASetStopTime");
  if (!sens.empty()) {
    check(IDASensReInit(ida, IDA_STAGGERED, yS, ypS), "IDASensReInit");
    check(IDASetSensErrCon(ida, SUNTRUE), "IDASetSensErrCon");
  }
}

void Simulator::Impl::beginPassage(SimulationSummary& sum, double t) {
  SimulationSummary::SingularPassage p;
  p.t_enter = p.t_leave = t;
  p.smallest = monitor.smallest();
  for (int r : monitor.nearlyDependentRows()) p.rows.push_back(model.constraintName(eq.constraints().modelRow(r)));
  sum.passages.push_back(std::move(p));
}

void Simulator::Impl::run(std::span<const double> p, SimulationResult& r) {
  const auto start = std::chrono::steady_clock::now();
  if (static_cast<int>(p.size()) != model.np())
    throw std::invalid_argument("expected " + std::to_string(model.np()) + " parameter values, got " +
                                std::to_string(p.size()));
  r.sens = sens;
  r.summary = SimulationSummary();
  SimulationSummary& sum = r.summary;
  sum.analysis = eq.analysis();
  sum.t_end = times.front();
  sizeResult(r, static_cast<Eigen::Index>(times.size()));
  Eigen::Index row = 0;
  if (startRun(p, sum)) {
    // First sample: the initial state itself.
    std::vector<const double*> sptr(sens.size());
    for (size_t k = 0; k < sens.size(); ++k) sptr[k] = start_s[k].data();
    sampler.start(geo, times.front(), start_s, start_sp);
    sampler.record(r, row++, times.front(), start_y.data(), start_yp.data(), sptr);
    const int flag = integrate(r, row);
    concludeRun(sum, flag, row);
  }
  sizeResult(r, row);
  for (int d = 0; d < static_cast<int>(geo.value.driver_offset.size()); ++d)
    sum.driver_positions.push_back(eq.constraints().driverPosition(geo.value, d, sum.t_end)),
        sum.driver_slides.push_back(model.drivers()[static_cast<size_t>(d)].kind == Driver::Kind::Slide);
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void Simulator::Impl::sizeResult(SimulationResult& r, Eigen::Index rows) const {
  const int nq = eq.nq();
  r.t.conservativeResize(rows);
  r.q.conservativeResize(sampler.outputsOnly() ? 0 : rows, nq);
  r.v.conservativeResize(sampler.outputsOnly() ? 0 : rows, nq);
  r.points.conservativeResize(rows, sampler.pointColumns());
  if (eq.analysis() == Analysis::Dynamic) r.lambda.conservativeResize(rows, eq.nc());
  r.dq.resize(opt.body_sensitivities ? sens.size() : 0);
  r.dpoints.resize(sens.size(), rows, r.points.cols());
  for (auto& m : r.dq) m.conservativeResize(rows, nq);
}

bool Simulator::Impl::startRun(std::span<const double> p, SimulationSummary& sum) {
  auto stop = [&](StopReason reason, std::string cause) {
    sum.reason = reason;
    sum.cause = std::move(cause);
    sum.ida_flag = "none";
    return false;
  };
  for (size_t k = 0; k < p.size(); ++k)
    if (!std::isfinite(p[k])) {
      geo = Geometry();  // no driver angles from a set that has none
      return stop(StopReason::NonFiniteParameter, "parameter '" + model.parameters()[k].name + "' is " +
                                                      (std::isnan(p[k]) ? "NaN" : "infinite") + ", not a finite number");
    }
  geo = computeGeometry(model, p, sens);
  if (!geo.value.degenerate.empty())
    return stop(StopReason::DegenerateGeometry, "degenerate geometry: " + geo.value.degenerate);
  data.setGeometry(&geo);
  // A start at a singular configuration: rank loss of Phi_q(q0), judged row
  // by row relative to each row's size (scale-free).
  const DofReport rank0 = monitor.startRank(geo);
  if (!rank0.redundant.empty())
    return stop(StopReason::SingularAtStart, "singular configuration at the start: Phi_q loses rank (" +
                                                 model.constraintName(eq.constraints().modelRow(rank0.redundant[0])) +
                                                 ")");
  if (data.form != DynamicForm::Ggl) useForm(DynamicForm::Ggl);  // the last run ended damped
  eq.initialValues(data, model, p, times.front(), start_y, start_yp, start_s, start_sp, start_ypp);
  monitor.start(geo, times.front(), times.back(), start_y.data());
  sum.singularity_measure = 1.0;
  const auto n = static_cast<Eigen::Index>(eq.size());
  Eigen::Map<Eigen::VectorXd>(serialData(y), n) = start_y;
  Eigen::Map<Eigen::VectorXd>(serialData(yp), n) = start_yp;
  check(IDAReInit(ida, times.front(), y, yp), "IDAReInit");
  check(IDASetInitStep(ida, firstStep(start_y, start_ypp)), "IDASetInitStep");
  // A start close to (not at) a dead centre may need first steps far below
  // the floor; the start is assembled and of full rank, so nothing is
  // crawled towards there.
  check(IDASetMinStep(ida, 1e-6 * min_step), "IDASetMinStep");
  floored = false;
  if (!sens.empty()) {
    for (size_t k = 0; k < sens.size(); ++k) {
      Eigen::Map<Eigen::VectorXd>(serialData(yS[k]), n) = start_s[k];
      Eigen::Map<Eigen::VectorXd>(serialData(ypS[k]), n) = start_sp[k];
    }
    check(IDASensReInit(ida, IDA_STAGGERED, yS, ypS), "IDASensReInit");
    check(IDASetSensErrCon(ida, SUNTRUE), "IDASetSensErrCon");  // IDASensReInit may leave it off
  }
  to_outputs = opt.step_to_outputs && times.size() > 1;
  check(IDASetStopTime(ida, to_outputs ? times[1] : times.back()), "IDASetStopTime");
  error = nullptr;
  ida_message.clear();
  history.reset(static_cast<int>(n));
  history.push(times.front(), start_y.data());  // also the state a failure in the first step reports on
  return true;
}

int Simulator::Impl::integrate(SimulationResult& r, Eigen::Index& row) {
  SimulationSummary& sum = r.summary;
  const auto nt = static_cast<Eigen::Index>(times.size());
  double tret = times.front();
  int flag = IDA_SUCCESS;
  const bool dynamic = eq.analysis() == Analysis::Dynamic;
  auto nextStop = [&] { return to_outputs ? times[static_cast<size_t>(row)] : times.back(); };
  while (row < nt) {
    flag = IDASolve(ida, times.back(), &tret, ytmp, yp, IDA_ONE_STEP);
    if (error) std::rethrow_exception(error);
    if (flag < 0) {
      // Dynamic analysis, close to a singular configuration: the GGL form's
      // corrector failed there; go on from the last step in the damped form.
      if (dynamic && data.form == DynamicForm::Ggl && history.newestTime() > times.front() &&
          (monitor.afresh(history.newestTime(), history.newest(), LS, A), monitor.smallest() < kFailedNear)) {
        enterDamped(history.newestTime(), sum, nextStop());
        continue;
      }
      break;
    }
    history.push(tret, serialData(ytmp));  // y(tret): the last successful step
    if (!floored) {
      double h = 0;
      check(IDAGetLastStep(ida, &h), "IDAGetLastStep");
      if (std::abs(h) >= min_step) check(IDASetMinStep(ida, min_step), "IDASetMinStep"), floored = true;
    }
    // Outputs passed by this step, interpolated from IDAS's history.
    if (!sens.empty()) loadSensitivityEnd(tret);
    if (row < nt && times[static_cast<size_t>(row)] <= tret * (1 + 1e-15)) {
      int order = 0;
      IDAGetLastOrder(ida, &order);
      sampler.loadStep(tret, order, history);
      row = sampler.recordStep(r, row, tret);
    }
    sum.t_end = tret;
    sum.singularity_measure = monitor.afterStep(history.newestTime(), history.newest(), LS, A);
    if (dynamic) {
      if (passSingular(tret, sum, nextStop())) break;
    } else if (sum.singularity_measure < opt.singular_threshold) {
      flag = IDA_SUCCESS;
      sum.reason = StopReason::SingularConfiguration;
      sum.cause = monitor.stopCause(sum.singularity_measure);
      break;
    }
    if (monitor.foldAhead(tret, history, sum)) break;
    if (flag == IDA_TSTOP_RETURN) {
      if (!to_outputs || row >= nt) break;
      check(IDASetStopTime(ida, times[static_cast<size_t>(row)]), "IDASetStopTime");  // the next output
    }
  }
  return flag;
}

void Simulator::Impl::enterDamped(double t, SimulationSummary& sum, double next_stop) {
  switchForm(DynamicForm::Damped, t, sum, next_stop);
  beginPassage(sum, t);
  damped_since = t;
}

bool Simulator::Impl::passSingular(double tret, SimulationSummary& sum, double next_stop) {
  // A free motion carries itself through an isolated singular
  // configuration: there the damped form, back to GGL once past it.
  const double sigma = monitor.smallest();
  if (data.form == DynamicForm::Ggl && sigma < kEnterDamped) {
    enterDamped(tret, sum, next_stop);
  } else if (data.form == DynamicForm::Damped) {
    // A motion that cannot go on (a driver pushing into a dead centre,
    // an assembly lost) leaves its constraints: a true stop.
    const auto [row_violated, ratio] =
        eq.worstConstraintViolation(data, tret, history.newest(), opt.atol, model.lengthScale());
    if (ratio > kLostConstraint) {
      std::ostringstream os;
      os << "singular configuration the motion cannot pass: in the damped form from t = " << damped_since
         << " s, constraint " << model.constraintName(row_violated) << " is violated by " << ratio
         << " times its tolerance";
      sum.reason = StopReason::SingularConfiguration;
      sum.cause = os.str();
      return true;
    }
    if (sigma > kLeaveDamped) {
      switchForm(DynamicForm::Ggl, tret, sum, next_stop);
      sum.passages.back().t_leave = tret;
    }
  }
  return false;
}

void Simulator::Impl::concludeRun(SimulationSummary& sum, int flag, Eigen::Index row) {
  fillCounters(sum);
  if (data.form == DynamicForm::Damped && !sum.passages.empty()) sum.passages.back().t_leave = sum.t_end;
  sum.ida_flag = idasFlagName(flag);
  if (flag < 0) {
    sum.singularity_measure = monitor.afresh(history.newestTime(), history.newest(), LS, A);
    // Close to a dead centre the solution's rates grow without bound and IDAS
    // fails just before the threshold is reached: say so.
    const bool singular = sum.singularity_measure < 0.1;
    sum.reason = singular ? StopReason::SingularConfiguration : StopReason::IntegratorFailure;
    sum.cause = singular ? SingularityMonitor::singularCause(sum.singularity_measure)
                         : std::string("integrator failure: ") + ida_message;
  } else if (row < static_cast<Eigen::Index>(times.size()) && sum.reason == StopReason::None) {
    sum.reason = StopReason::StoppedEarly;
    sum.cause = "stopped before the last output time";
  }
}
}  // namespace mechsynth::multibody
