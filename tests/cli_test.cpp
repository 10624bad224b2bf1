// The command-line front: usage, help, option parsing errors.
#include <gtest/gtest.h>

#include "core/error.h"
#include "server/args.h"
#include "tests/test_util.h"

using namespace meshrig;
using meshrig::test::run;
using meshrig::test::sh_quote;

static std::string bin() { return sh_quote(meshrig::test::meshrig_bin().string()); }

TEST(Cli, HelpListsCommands) {
  auto r = run(bin() + " --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("commands:"), std::string::npos);
}

TEST(Cli, UnknownCommandIsUsageError) {
  auto r = run(bin() + " frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown command"), std::string::npos);
}

TEST(Args, ParsesOptionsFlagsAndPositionals) {
  cli::CommandSpec spec{"t", "t X", "", {{"json", "", "json out"}, {"output", "DIR", "out", "", 'o'}}, 1, 1};
  const char* argv[] = {"mesh.off", "--json", "-o", "dir"};
  auto a = cli::parse(spec, 4, const_cast<char**>(argv));
  EXPECT_TRUE(a.flag("json"));
  EXPECT_EQ(a.get_or("output", ""), "dir");
  ASSERT_EQ(a.positionals.size(), 1u);
}

TEST(Args, RejectsUnknownAndBadValues) {
  cli::CommandSpec spec{"t", "t", "", {{"n", "N", "count"}}, 0, 0};
  const char* bad_opt[] = {"--nope"};
  EXPECT_THROW(cli::parse(spec, 1, const_cast<char**>(bad_opt)), Error);
  const char* bad_val[] = {"--n", "x"};
  auto a = cli::parse(spec, 2, const_cast<char**>(bad_val));
  EXPECT_THROW(a.get_int("n", 1, 0, 10), Error);
}

TEST(Args, OptionalValue) {
  cli::CommandSpec spec{"t", "t", "", {{"fill", "N", "fill", "", 0, "", true}}, 0, 0};
  const char* bare[] = {"--fill"};
  auto a = cli::parse(spec, 1, const_cast<char**>(bare));
  EXPECT_TRUE(a.flag("fill"));
  EXPECT_EQ(a.get_or("fill", "x"), "");
  const char* valued[] = {"--fill=12"};
  EXPECT_EQ(cli::parse(spec, 1, const_cast<char**>(valued)).get_int("fill", 0, 3, 100), 12);
  EXPECT_NE(cli::help_text(spec).find("--fill[=N]"), std::string::npos);
}
