// What a new user types or feeds in first (issue 25): nothing hangs or crashes, and an option that would have no
// effect is refused. Each bad case exits 2 at once, naming the input and the fix; one short run (teleop without a
// master) checks that the node says what it missed.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "tests/support/process.hpp"

namespace mmt::test {
namespace {

const std::string kControlled = MMT_CONTROLLED_BIN;
const std::string kMaster = MMT_MASTER_BIN;
const std::string kTrackEval = MMT_TRACK_EVAL_BIN;
const std::string kSeeds = std::string(MMT_SOURCE_DIR) + "/tests/fuzz/corpus/mesh_file/";

void expect_refused(const ProcessResult& r, const std::string& fragment) {
  EXPECT_FALSE(r.timed_out) << "still running: " << r.output;
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(fragment), std::string::npos) << "no '" << fragment << "' in: " << r.output;
}

// A PLY cut before end_header made both programs spin for ever, deaf to SIGINT and SIGTERM; one whose faces name
// vertices it lacks aborted inside assimp (exit 134). Both are refused promptly, naming the file and the fault.
TEST(FirstUse, BrokenMeshFilesAreRefusedPromptly) {
  const std::string cut = kSeeds + "cut-before-end-header-spun-assimp.ply";
  const std::string few = kSeeds + "fewer-vertices-than-faces-aborted-assimp.ply";
  for (const std::string& bin : {kControlled, kTrackEval}) {
    expect_refused(run_process({bin, "--object", "mesh:" + cut, "--frames", "1"}, 15),
                   cut + " is refused: its header ends before 'end_header'");
    expect_refused(run_process({bin, "--object", "mesh:" + few, "--frames", "1"}, 15),
                   "face 2 names vertex 4, but the file has 4 vertices");
  }
}

// A DISPLAY nobody answers made VTK abort (exit 134): it is found before VTK is asked.
TEST(FirstUse, ADisplayThatDoesNotAnswerIsRefusedNamingIt) {
  for (const std::string& bin : {kControlled, kMaster}) {
    for (const char* opt : {"--view", "--screenshot"}) {
      std::vector<std::string> args = {"/usr/bin/env", "DISPLAY=:7351", bin, opt};
      if (std::string(opt) == "--screenshot") args.push_back(make_temp_dir("display") + "/shot.png");
      args.insert(args.end(), {"--duration", "1"});
      expect_refused(run_process(args, 15), "DISPLAY=:7351 does not answer");
      expect_refused(run_process(args, 15), "xvfb-run -a");
    }
  }
}

TEST(FirstUse, AnObjectLibraryThatIsADirectoryIsRefused) {
  const std::string dir = make_temp_dir("objects");
  for (const std::string& bin : {kControlled, kTrackEval})
    expect_refused(run_process({bin, "--objects", dir, "--frames", "1"}, 15), dir + " is a directory");
}

TEST(FirstUse, AnInterfaceThisHostLacksIsRefusedListingItsAddresses) {
  for (const std::string& bin : {kControlled, kMaster}) {
    expect_refused(run_process({bin, "--interface", "192.0.2.1", "--duration", "1"}, 15),
                   "--interface 192.0.2.1: not an address of this host; use one of: ");
    expect_refused(run_process({bin, "--interface", "0.0.0.0", "--duration", "1"}, 15), "127.0.0.1");
  }
}

// --help of every program prints the help and runs nothing (the preprocessing bench ran and printed zeros).
TEST(FirstUse, HelpRunsNothing) {
  for (const std::string& bin : {kControlled, kMaster, kTrackEval, std::string(MMT_BENCH_PREPROCESS_BIN)}) {
    const auto r = run_process({bin, "--help"}, 15);
    EXPECT_EQ(r.exit_code, 0) << bin << ": " << r.output;
    EXPECT_NE(r.output.find("usage: "), std::string::npos) << bin << ": " << r.output;
    EXPECT_EQ(r.output.find("ms per frame"), std::string::npos) << bin << " ran: " << r.output;
  }
}

// Options that would have no effect are refused, in one wording, naming what they need.
TEST(FirstUse, OptionsThatDoNotApplyAreRefused) {
  const std::string dir = make_temp_dir("inapplicable");
  std::ofstream(dir + "/falcon.bin") << "firmware";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{kControlled, "--scenario", "teleop", "--source", "pcd:" + dir}, "--scenario applies only with --source synthetic"},
      {{kControlled, "--world-friction", "0.8"}, "--world-friction applies only with --scenario teleop"},
      {{kControlled, "--no-estimation"}, "--no-estimation applies only with the simulated slave"},
      {{kControlled, "--symmetry", "axial"}, "--symmetry applies only with a mesh object"},
      {{kMaster, "--falcon-firmware", dir + "/falcon.bin"}, "--falcon-firmware applies only with --device falcon"},
      {{kMaster, "--device", "falcon", "--falcon-firmware", dir + "/none.bin"}, "none.bin': does not exist"},
      {{kMaster, "--hid-mode", "rate"}, "--hid-mode applies only with --device hid"},
      {{kMaster, "--sim-push-pattern", "alternate"}, "--sim-push-pattern applies only with --sim-script push"},
      {{kTrackEval, "--scenario", "fast", "--sequence", dir}, "--scenario applies only with a synthetic run"},
  };
  for (auto [args, fragment] : cases) {
    args.insert(args.end(), {"--duration", "1"});
    if (args[0] == kTrackEval) args.resize(args.size() - 2);  // it has no --duration
    expect_refused(run_process(args, 15), fragment);
  }
}

// Fast DDS ignores an unknown element under <participant> (and refuses one in <rtps> without naming it).
TEST(FirstUse, AnUnknownQosElementIsNamed) {
  const std::string dir = make_temp_dir("qos-element");
  std::ifstream in(std::string(MMT_SOURCE_DIR) + "/qos/mmt.xml");
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = xml.find("<domainId>");
  ASSERT_NE(at, std::string::npos);
  std::ofstream(dir + "/q.xml") << xml.insert(at, "<domainID>3</domainID>");
  for (const std::string& bin : {kControlled, kMaster})
    expect_refused(run_process({bin, "--qos", dir + "/q.xml", "--duration", "1"}, 15),
                   "<participant profile_name=\"mmt_participant\"> has an unknown element <domainID>");
}

// A teleop run that no master joined says so (a slave that held still all run is otherwise a silent zero).
TEST(FirstUse, TeleopWithoutAMasterSaysNoMasterWasFound) {
  const std::string dir = make_temp_dir("no-master");
  const auto r = run_process({kControlled, "--scenario", "teleop", "--duration", "3", "--domain", "211",
                              "--summary-json", dir + "/c.json"}, 30);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("no master found: no operator command"), std::string::npos) << r.output;
  EXPECT_FALSE(read_json(dir + "/c.json")["slave"]["master_found"].get<bool>());
}

// The probe run of issue 41: each small mistake is refused at once (exit 2, before DDS), naming the option and
// the fix. Without --sim-target's check the push script pushed the first box; without --log's, the run went on and
// exited 0 with no logs; without the folder check, --screenshot failed only at the end of the run.
TEST(FirstUse, TheProbeRunsSmallMistakesAreRefusedNamingTheOption) {
  const std::string dir = make_temp_dir("probe");
  std::ofstream(dir + "/cut.xml") << "<dds><profiles><participant profile_name=";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{kMaster, "--sim-script", "push", "--sim-target", "nosuch"}, "--sim-target nosuch: no object of that name"},
      {{kMaster, "--observe", "--operator-strength", "20"}, "--operator-strength applies only with a commanding"},
      {{kControlled, "--scenario", "teleop", "--slave-apparent-mass", "5"},
       "--slave-apparent-mass: 5 is out of range [0, 0.5]"},
      {{kControlled, "--scenarioo", "translate"}, "unknown option --scenarioo (did you mean --scenario?)"},
      {{kMaster, "--stifness", "400"}, "(did you mean --stiffness?)"},
      {{kControlled, "--scenario", "teleop", "--scenario", "static"}, "--scenario is given twice"},
      {{kControlled, "--log", "/proc/forbidden"}, "--log '/proc/forbidden': cannot create or write"},
      {{kMaster, "--log", "/proc/forbidden"}, "--log '/proc/forbidden': cannot create or write"},
      {{kControlled, "--screenshot", dir + "/none/shot.png"}, "the folder '" + dir + "/none' does not exist"},
      {{kMaster, "--stiffness", "5000"}, "is felt as 15000 N/m, above the falcon-like device's maximum of 3000 N/m; "
                                         "give --stiffness 1000 or less"},
      {{kMaster, "--max-force", "20"}, "give --max-force 8 or less"},
      {{kMaster, "--discovery-server", "127.0.0.1:99999"}, "the port '99999' is not one of 1-65535"},
      {{kControlled, "--qos", std::string(MMT_SOURCE_DIR) + "/qos/secure.xml"}, "run scripts/make-security.sh DIR"},
      {{kMaster, "--qos", dir + "/cut.xml"}, "cut.xml' is not well-formed XML"},
      {{kControlled, "--object", "mesh:can.obj@top"}, "unknown placement '@top'; the one placement is @side"},
      {{kControlled, "--source", "pcd:" + dir + "/cut.xml"}, "is a file, not a folder; pcd: replays a folder"},
  };
  for (auto [args, fragment] : cases) {
    args.insert(args.end(), {"--duration", "1", "--domain", "212"});
    const auto t0 = std::chrono::steady_clock::now();
    expect_refused(run_process(args, 15), fragment);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5)) << args[1] << ": not refused up front";
  }
}

// An --roi that leaves no floor names --roi (it said only "no floor plane found").
TEST(FirstUse, AnRoiThatLeavesNoFloorIsNamed) {
  expect_refused(run_process({kControlled, "--roi", "-0.1,0.1,-0.1,0.1,0.3,0.5", "--duration", "2", "--domain", "212"},
                             20),
                 "--roi: no floor plane found in the first frame inside the crop");
}

// A further object detection does not find names the clusters it saw (it named none), like the first's mismatch.
TEST(FirstUse, ASecondObjectNotFoundNamesTheClosestClusters) {
  const std::string dir = make_temp_dir("second-object");
  const auto rec = run_process({kControlled, "--scenario", "two-objects", "--frames", "2", "--record", dir + "/rec",
                                "--domain", "212"}, 60);
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  const auto bad = run_process({kControlled, "--source", "pcd:" + dir + "/rec", "--object",
                                "box:0.21x0.09x0.06,box:0.20x0.15x0.05", "--domain", "212"}, 60);
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("no box like 'box:0.20x0.15x0.05' (0.200 x 0.150 x 0.050 m) beside the objects before "
                            "it in the first frame; the closest: 0.1"), std::string::npos) << bad.output;
}

// scripts/session-plot.sh on a master's log without a slave (transparency.csv: a header only) failed half way in
// gnuplot; it plots the model's panels and says the force panel is empty.
TEST(FirstUse, SessionPlotOfAMasterWithoutASlaveDrawsTheModel) {
  if (run_process({"/bin/sh", "-c", "command -v gnuplot"}, 10).exit_code != 0) GTEST_SKIP() << "no gnuplot";
  const std::string dir = make_temp_dir("session-plot");
  std::ofstream(dir + "/model.csv") << "stamp_ns,object_id,model_x,model_y,model_z,truth_x,truth_y,truth_z,error_mm,"
                                       "quality,pose_age_ms\n1000000000,1,0,0,0.03,0,0,0.03,1.0,1,4\n"
                                       "2000000000,1,0.001,0,0.03,0,0,0.03,1.2,1,4\n";
  std::ofstream(dir + "/haptic.csv") << "tick,stamp_ns,gap_us\n1,1000000000,0\n2,1001000000,0\n";
  std::ofstream(dir + "/transparency.csv") << "command_seq,felt_x,felt_y,felt_z,felt_contact,slave_x,slave_y,slave_z,"
                                              "slave_contact,error_n\n";
  const auto r = run_process({std::string(MMT_SOURCE_DIR) + "/scripts/session-plot.sh", dir}, 30);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("the force panel is empty"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::file_size(dir + "/session.png") > 0) << r.output;
}

// One commanding station never hears "another station commands the slave" (the slave's first states follow no
// writer yet: that counted two command changes); an observer alone is said to be one, not "no master found".
TEST(FirstUse, OneStationCommandsAndAnObserverIsNotMistakenForNoMaster) {
  const std::string dir = make_temp_dir("one-station");
  for (const bool observe : {false, true}) {
    std::vector<std::string> m = {kMaster, "--duration", "7", "--domain", "213", "--summary-json", dir + "/m.json"};
    if (observe) m.push_back("--observe");
    Process master(m);
    std::this_thread::sleep_for(std::chrono::seconds(1));
    const auto c = run_process({kControlled, "--scenario", "teleop", "--duration", "5", "--domain", "213"}, 30);
    const auto r = master.wait(30);
    ASSERT_EQ(c.exit_code, 0) << c.output;
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.find("another station commands the slave"), std::string::npos) << r.output;
    if (observe) {
      EXPECT_NE(c.output.find("no commanding master found: a master reads mmt/slave"), std::string::npos) << c.output;
    } else {
      EXPECT_LE(read_json(dir + "/m.json")["command_changes"].get<int>(), 1) << r.output;
      EXPECT_EQ(c.output.find("master found"), std::string::npos) << c.output;
    }
  }
}

// One name per option across the programs; mmt-track-eval's old spellings still work, with a note.
TEST(FirstUse, TrackEvalTakesTheControlledNamesAndNotesTheOldOnes) {
  const auto help = run_process({kTrackEval, "--help"}, 15);
  for (const char* opt : {"--leaf-mm", "--covariance-mm", "--tracker-threads"})
    EXPECT_NE(help.output.find(opt), std::string::npos) << opt;
  const auto old = run_process({kTrackEval, "--leaf", "8", "--threads", "1", "--sweep", "particles=ten"}, 15);
  expect_refused(old, "--leaf is deprecated: use --leaf-mm");
  EXPECT_NE(old.output.find("--threads is deprecated: use --tracker-threads"), std::string::npos) << old.output;
  expect_refused(run_process({kTrackEval, "--symmetry", "auto", "--sweep", "particles=ten"}, 15),
                 "--sweep particles: 'ten'");  // auto is accepted: the sweep is what is refused
}

}  // namespace
}  // namespace mmt::test
