// mmt-controlled: thin entry point over the controlled-domain library (see controlled_node.hpp).
#include <cstdio>

#include "common/log.hpp"
#include "common/main_support.hpp"
#include "common/summary.hpp"
#include "domains/controlled/node/controlled_node.hpp"

int main(int argc, char** argv) {
  return mmt::run_main("controlled", argc, argv, [](int n, char** v) {
    const auto config = mmt::controlled::parse_controlled_args(n, v);
    if (!config) return 0;
    nlohmann::json summary = mmt::controlled::run_controlled(*config);
    // A slave that no operator command reached ran without a master: said in the summary and the log.
    if (summary.contains("slave"))
      summary["slave"]["master_found"] = summary["slave"]["commands_received"].get<unsigned long long>() > 0;
    if (!config->common.summary_json.empty()) mmt::write_json_file(config->common.summary_json, summary);
    std::printf("controlled: %llu frames, %llu poses published, tracking %.1f ms mean (p99 %.1f)",
                summary["frames"].get<unsigned long long>(), summary["poses_published"].get<unsigned long long>(),
                summary["tracking_ms"]["mean"].get<double>(), summary["tracking_ms"]["p99"].get<double>());
    if (summary.contains("error_mm"))
      std::printf(", error vs truth %.1f mm mean / %.1f mm max", summary["error_mm"]["mean"].get<double>(),
                  summary["error_mm"]["max"].get<double>());
    std::printf("\n");
    if (summary.contains("slave")) {
      const auto& sl = summary["slave"];
      std::printf("controlled slave: %llu commands (%llu refused, %llu holds), contact force %.2f N mean / %.2f N max",
                  sl["commands_received"].get<unsigned long long>(), sl["commands_rejected"].get<unsigned long long>(),
                  sl["holds"].get<unsigned long long>(), sl["contact_force_n"]["mean"].get<double>(),
                  sl["contact_force_n"]["max"].get<double>());
      if (summary.contains("world") && !summary["world"]["objects"].empty())
        std::printf(", remote box pushed %.1f mm", summary["world"]["objects"][0]["displacement_m"].get<double>() * 1e3);
      if (sl["handovers"].get<unsigned long long>() > 0)
        std::printf(", %llu hand-overs (gap %.2f s, tool jump %.1f mm at most)", sl["handovers"].get<unsigned long long>(),
                    sl["handover_gap_s"].get<double>(), sl["handover_tool_jump_mm"].get<double>());
      std::printf("\n");
      std::fflush(stdout);  // the warning after the line it explains
      // A master that reads mmt/slave but sends nothing is an observer (mmt-master --observe): it was found.
      if (!sl["master_found"].get<bool>() && sl["state_readers"].get<int>() > 0)
        mmt::log::warn("no commanding master found: a master reads mmt/slave but no operator command (mmt/operator) "
                       "arrived (an --observe station sends none), so the slave held still all run; start an "
                       "mmt-master without --observe on the same --domain and QoS");
      else if (!sl["master_found"].get<bool>())
        mmt::log::warn("no master found: no operator command (mmt/operator) arrived, so the slave held still all "
                       "run; start mmt-master on the same --domain and QoS (see README, Teleoperation)");
    }
    if (summary.contains("error")) {
      mmt::log::error("%s", summary["error"].get<std::string>().c_str());
      return summary.value("error_kind", "runtime") == "config" ? 2 : 1;
    }
    return 0;
  });
}
