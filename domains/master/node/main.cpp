// mmt-master: thin entry point over the master-domain library (see master_node.hpp).
#include <cstdio>

#include "common/log.hpp"
#include "common/main_support.hpp"
#include "common/summary.hpp"
#include "domains/master/node/master_node.hpp"

int main(int argc, char** argv) {
  return mmt::run_main("master", argc, argv, [](int n, char** v) {
    const auto config = mmt::master::parse_master_args(n, v);
    if (!config) return 0;
    const nlohmann::json s = mmt::master::run_master(*config);
    if (!config->common.summary_json.empty()) mmt::write_json_file(config->common.summary_json, s);
    if (!s["haptic"]["realtime"].get<bool>())
      mmt::log::warn("haptic thread ran without SCHED_FIFO (%s)", s["haptic"]["realtime_note"].get<std::string>().c_str());
    std::printf("master: %d objects, %llu poses received, haptic %.1f Hz (period error p99 %.0f us, %llu overruns), "
                "max force %.2f N, %llu contact ticks",
                s["objects"].get<int>(), s["poses_received"].get<unsigned long long>(),
                s["haptic"]["rate_hz"].get<double>(), s["haptic"]["period_error_us"]["p99"].get<double>(),
                s["haptic"]["overruns"].get<unsigned long long>(), s["max_force_n"].get<double>(),
                s["contact_ticks"].get<unsigned long long>());
    if (s.contains("model_error_mm"))
      std::printf(", model error %.1f mm mean / %.1f mm max", s["model_error_mm"]["mean"].get<double>(),
                  s["model_error_mm"]["max"].get<double>());
    std::printf("\n");
    if (s.contains("transparency")) {
      const auto& t = s["transparency"];
      std::printf("master transparency: force error %.2f N rms / %.2f N p99 over %llu pairs, largest force step "
                  "%.3f N, largest correction step %.3f N",
                  t["force_error_n"]["rms"].get<double>(), t["force_error_n"]["p99"].get<double>(),
                  t["pairs"].get<unsigned long long>(), t["force_step_max_n"].get<double>(),
                  t["correction_step_max_n"].get<double>());
      if (s.contains("model_error_final_mm"))
        std::printf(", model error after the push %.2f mm / %.2f deg", s["model_error_final_mm"].get<double>(),
                    s["model_error_final_deg"].get<double>());
      std::printf("\n");
    }
    if (s.contains("error")) {
      mmt::log::error("%s", s["error"].get<std::string>().c_str());
      return 1;
    }
    return 0;
  });
}
