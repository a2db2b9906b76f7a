#include "common/cli.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "common/error.hpp"
#include "tests/support/expect_error.hpp"

namespace mmt {
namespace {

struct Parsed {
  CommonOptions common;
  std::string mode = "a";
  int count = 3;
  bool verbose = false;
};

bool parse(Parsed& p, std::vector<const char*> args) {
  args.insert(args.begin(), "prog");
  CliParser cli("prog", "test program");
  add_common_options(cli, p.common);
  cli.choice("mode", &p.mode, {"a", "b"}, "mode");
  cli.option("count", "N", &p.count, "count", 1, 10);
  cli.flag("verbose", &p.verbose, "talk");
  return cli.parse(static_cast<int>(args.size()), args.data());
}

TEST(CliParser, ParsesBothValueForms) {
  Parsed p;
  ASSERT_TRUE(parse(p, {"--duration", "2.5", "--count=7", "--mode", "b", "--verbose", "--qos", "x.xml"}));
  EXPECT_DOUBLE_EQ(p.common.duration_s, 2.5);
  EXPECT_EQ(p.count, 7);
  EXPECT_EQ(p.mode, "b");
  EXPECT_TRUE(p.verbose);
  EXPECT_EQ(p.common.qos_file, "x.xml");
}

TEST(CliParser, HelpReturnsFalseAndListsOptions) {
  Parsed p;
  EXPECT_FALSE(parse(p, {"--help"}));
  CliParser cli("prog", "desc");
  add_common_options(cli, p.common);
  EXPECT_NE(cli.help().find("--summary-json FILE"), std::string::npos);
  EXPECT_NE(cli.help().find("exit codes"), std::string::npos);
}

// The help shows each option's default: the bound field's value when the option was declared.
TEST(CliParser, HelpShowsTheDefaultsOfTheBoundFields) {
  Parsed p;
  CliParser cli("prog", "desc");
  cli.choice("mode", &p.mode, {"a", "b"}, "mode");
  cli.option("count", "N", &p.count, "count", 1, 10);
  double gain = 0.25;
  cli.option("gain", "G", &gain, "gain (default: the profile's)", 0.0, 1.0);
  const std::string h = cli.help();
  EXPECT_NE(h.find("mode (default a)"), std::string::npos) << h;
  EXPECT_NE(h.find("count (default 3) [1, 10]"), std::string::npos) << h;
  EXPECT_EQ(h.find("(default 0.25)"), std::string::npos) << "a help that names its default keeps its own words";
}

TEST(CliParser, InterfaceAndDiscoveryServerAreCheckedAddresses) {
  Parsed p;
  ASSERT_TRUE(parse(p, {"--interface", "10.0.0.2", "--discovery-server", "203.0.113.7:11811"}));
  EXPECT_EQ(p.common.interface_address, "10.0.0.2");
  EXPECT_EQ(p.common.discovery_server, "203.0.113.7:11811");
  for (const char* bad : {"10.0.0", "10.0.0.256", "a.b.c.d"}) {
    Parsed q;
    test::expect_config_error([&] { parse(q, {"--interface", bad}); }, "--interface");
  }
  for (const char* bad : {"203.0.113.7:0", "203.0.113.7:99999", "203.0.113.7:port"}) {
    Parsed q;
    test::expect_config_error([&] { parse(q, {"--discovery-server", bad}); }, "' is not one of 1-65535");
  }
  for (const char* bad : {"203.0.113.7", "host:11811", "1.2.3:11811"}) {
    Parsed q;
    test::expect_config_error([&] { parse(q, {"--discovery-server", bad}); }, "use ADDR:PORT");
  }
}

void expect_error(std::vector<const char*> args, const std::string& fragment) {
  Parsed p;
  test::expect_config_error([&] { parse(p, args); }, fragment);
}

TEST(CliParser, BadInputNamesTheOptionAndTheFix) {
  expect_error({"--count", "11"}, "--count: 11 is out of range [1, 10]");
  expect_error({"--count", "3x"}, "'3x' is not a number");
  expect_error({"--duration", "-1"}, "--duration");
  expect_error({"--duration", "nan"}, "--duration");
  expect_error({"--mode", "c"}, "use one of a|b");
  expect_error({"--bogus"}, "unknown option --bogus");
  expect_error({"--count"}, "needs a value");
  expect_error({"stray"}, "unexpected argument 'stray'");
  expect_error({"--verbose=1"}, "takes no value");
}

// A misspelt option is answered with the nearest valid name; one far from every name gets no guess.
TEST(CliParser, AMisspeltOptionNamesTheNearestValidOne) {
  expect_error({"--cuont", "3"}, "unknown option --cuont (did you mean --count?)");
  expect_error({"--duraton", "3"}, "(did you mean --duration?)");
  expect_error({"--verbos"}, "(did you mean --verbose?)");
  Parsed p;
  try {
    parse(p, {"--zzzzzz"});
    ADD_FAILURE() << "--zzzzzz accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
  }
}

// A repeated option was silently last-wins; it is refused, naming it (and the help says so).
TEST(CliParser, AnOptionGivenTwiceIsRefused) {
  expect_error({"--count", "3", "--count=4"}, "--count is given twice; give it once");
  expect_error({"--verbose", "--verbose"}, "--verbose is given twice");
  Parsed p;
  CliParser cli("prog", "desc");
  add_common_options(cli, p.common);
  EXPECT_NE(cli.help().find("a repeated one is refused"), std::string::npos);
}

TEST(CliParser, BadValueLeavesTheFieldUntouched) {
  Parsed p;
  EXPECT_THROW(parse(p, {"--count", "42"}), ConfigError);
  EXPECT_EQ(p.count, 3);
}

// A count given as a fraction is "not an integer", not "not a number" (it is one).
TEST(CliParser, AFractionForAnIntegerOptionSaysNotAnInteger) {
  Parsed p;
  test::expect_config_error([&] { parse(p, {"--count", "2.5"}); }, "--count: '2.5' is not an integer");
  test::expect_config_error([&] { parse(p, {"--count", "two"}); }, "--count: 'two' is not a number");
}

// An option that would have no effect is refused in one wording; one left out, or one that applies, is not.
TEST(CliParser, OnlyWithRefusesAGivenOptionThatDoesNotApply) {
  CliParser cli("prog", "test program");
  int count = 3;
  std::string mode = "a";
  cli.option("count", "N", &count, "count", 1, 10);
  cli.choice("mode", &mode, {"a", "b"}, "mode");
  const char* args[] = {"prog", "--count", "4"};
  ASSERT_TRUE(cli.parse(3, args));
  EXPECT_TRUE(cli.given("count"));
  EXPECT_FALSE(cli.given("mode"));
  test::expect_config_error([&] { cli.only_with("count", false, "--mode b"); },
                            "--count applies only with --mode b (here it would have no effect); leave it out");
  EXPECT_NO_THROW(cli.only_with("count", true, "--mode b"));
  EXPECT_NO_THROW(cli.only_with("mode", false, "--count"));
}

// A renamed option's old spelling still works, with a note on stderr naming the new one.
TEST(CliParser, ADeprecatedSpellingStillWorksWithANote) {
  CliParser cli("prog", "test program");
  double leaf = 10;
  cli.option("leaf-mm", "MM", &leaf, "leaf", 2, 50);
  cli.alias("leaf", "leaf-mm");
  const char* args[] = {"prog", "--leaf", "7"};
  ::testing::internal::CaptureStderr();
  ASSERT_TRUE(cli.parse(3, args));
  const std::string said = ::testing::internal::GetCapturedStderr();
  EXPECT_DOUBLE_EQ(leaf, 7);
  EXPECT_TRUE(cli.given("leaf-mm"));
  EXPECT_NE(said.find("--leaf is deprecated: use --leaf-mm"), std::string::npos) << said;
  CliParser fresh("prog", "test program");  // the old and the new spelling together are one option twice
  fresh.option("leaf-mm", "MM", &leaf, "leaf", 2, 50);
  fresh.alias("leaf", "leaf-mm");
  const char* both[] = {"prog", "--leaf", "7", "--leaf-mm", "8"};
  ::testing::internal::CaptureStderr();
  test::expect_config_error([&] { fresh.parse(5, both); }, "--leaf-mm is given twice");
  ::testing::internal::GetCapturedStderr();
}

// --interface must name an address of this host: 192.0.2.1 (TEST-NET-1) and 0.0.0.0 are refused, listing them.
TEST(CliParser, AnInterfaceThisHostLacksIsRefusedListingItsAddresses) {
  const std::vector<std::string> host = host_ipv4_addresses();
  ASSERT_NE(std::find(host.begin(), host.end(), "127.0.0.1"), host.end());
  CommonOptions o;
  o.interface_address = "127.0.0.1";
  EXPECT_NO_THROW(check_interface_address(o));
  o.interface_address = "192.0.2.1";
  test::expect_config_error([&] { check_interface_address(o); }, "--interface 192.0.2.1: not an address of this host");
  test::expect_config_error([&] { check_interface_address(o); }, "127.0.0.1");
  o.interface_address = "0.0.0.0";
  test::expect_config_error([&] { check_interface_address(o); }, "leave --interface out");
  o.interface_address.clear();
  EXPECT_NO_THROW(check_interface_address(o));
}

}  // namespace
}  // namespace mmt
