#pragma once
// A master that joins late: the controlled side runs first (its discovery samples written seconds before), the
// master starts `join_after_s` later. Shared by the plain and the network-emulated late-joiner tests.
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/process.hpp"

namespace mmt::test {

struct LateMasterRun {
  ProcessResult controlled, master;
  nlohmann::json mj;  //!< the master's summary
};

inline LateMasterRun run_late_master(const std::string& dir, const std::string& domain, double controlled_s,
                                     double master_s, const std::vector<std::string>& extra_args) {
  std::vector<std::string> c = {MMT_CONTROLLED_BIN, "--duration", std::to_string(controlled_s), "--domain", domain,
                                "--summary-json", dir + "/controlled.json"};
  std::vector<std::string> m = {MMT_MASTER_BIN, "--duration", std::to_string(master_s), "--domain", domain,
                                "--summary-json", dir + "/master.json"};
  c.insert(c.end(), extra_args.begin(), extra_args.end());
  m.insert(m.end(), extra_args.begin(), extra_args.end());
  LateMasterRun r;
  Process controlled(c);
  EXPECT_TRUE(controlled.wait_until_running()) << controlled.output_so_far();
  r.master = run_process(m, 30);
  r.controlled = controlled.wait(30);
  r.mj = read_json(dir + "/master.json");
  return r;
}

}  // namespace mmt::test
