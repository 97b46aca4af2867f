// End-to-end tests of the `peduncle` command line: run the real binary, read stdout, stderr
// and the exit code. Guards against wrong JSON fields or counts, lost label ids in convert,
// wrong exit codes and messages, and a subcommand without --help.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "CliRunner.h"
#include "TestSupport.h"
#include "peduncle/core/io/CloudIO.h"

using namespace peduncle;
using peduncle::test::TempDir;

namespace {

using test::CliRun;
using test::quote;

CliRun run(const std::string& args) {
  return test::runCli(args);
}

TEST(Cli, InfoJsonOnARealCapture) {
  const std::string path = test::dataFile("table_scene_mug_stereo_textured.pcd");
  CliRun r = run("info --json " + quote(path));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // exactly one JSON object on stdout
  EXPECT_EQ(j.at("points").get<std::size_t>(), 209280u);
  EXPECT_EQ(j.at("dropped").get<std::size_t>(), 640u * 480u - 209280u);
  EXPECT_EQ(j.at("fields"), nlohmann::json({"x", "y", "z", "rgba"}));
  ASSERT_EQ(j.at("bbox").at("min").size(), 3u);
  EXPECT_LT(j["bbox"]["min"][2].get<double>(), j["bbox"]["max"][2].get<double>());
  EXPECT_EQ(j.at("labels").at("unlabelled").get<std::size_t>(), 209280u);
  EXPECT_EQ(j.at("labels").at("peduncle").get<std::size_t>(), 0u);
}

TEST(Cli, InfoCountsLabelsIncludingForeignIds) {
  TempDir dir;
  auto cloud = test::makeCloud(100, false);  // 25 of each schema id
  cloud.labels()[0] = 9;
  ASSERT_TRUE(core::writeCloud(dir.file("c.ply"), cloud).ok());
  CliRun r = run("info --json " + quote(dir.file("c.ply")));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["labels"]["unlabelled"], 24);
  EXPECT_EQ(j["labels"]["pepper"], 25);
  EXPECT_EQ(j["labels"]["peduncle"], 25);
  EXPECT_EQ(j["labels"]["other"], 25);
  EXPECT_EQ(j["labels"]["9"], 1);
  CliRun text = run("info " + quote(dir.file("c.ply")));
  ASSERT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("peduncle"), std::string::npos);
}

TEST(Cli, ConvertRemapsLastStrawClassesAndChangesFormat) {
  TempDir dir;
  test::writeBytes(dir.file("straw.xyz"),
                   "0 0 0.3 200 20 20 1 1\n0 0.01 0.3 40 150 40 2 1\n0 0.02 0.3 30 120 30 3 0\n"
                   "0 0.03 0.3 30 120 30 5 0\n");
  CliRun r = run("convert " + quote(dir.file("straw.xyz")) + " " + quote(dir.file("out.pcd")) +
                 " --map 2=peduncle,3=other,1=pepper");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("keep label id 5"), std::string::npos) << r.err;
  core::ReadOptions lenient;
  lenient.validateLabels = false;
  auto loaded = core::readCloud(dir.file("out.pcd"), lenient);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  EXPECT_EQ(loaded.value().cloud.labels(),
            (std::vector<uint32_t>{1, 2, 3, 5}));  // 5 passes through
  EXPECT_EQ(loaded.value().cloud.colours()[1], (core::Rgb{40, 150, 40}));

  CliRun ascii = run("convert " + quote(dir.file("out.pcd")) + " " + quote(dir.file("a.ply")) +
                     " --ascii --map 5=0");
  ASSERT_EQ(ascii.code, 0) << ascii.err;
  EXPECT_NE(test::readBytes(dir.file("a.ply")).find("format ascii 1.0"), std::string::npos);
  auto strict = core::readCloud(dir.file("a.ply"));
  ASSERT_TRUE(strict.ok()) << strict.error().message();
  EXPECT_EQ(strict.value().cloud.labels(), (std::vector<uint32_t>{1, 2, 3, 0}));
}

TEST(Cli, ForeignLabelIdsAreRefusedWithTheConvertCommandThatRemapsThem) {
  TempDir dir;
  auto cloud = test::makeCloud(200, false);
  cloud.labels()[3] = 300;
  ASSERT_TRUE(core::writeCloud(dir.file("foreign.ply"), cloud).ok());
  for (const std::string& args :
       {"train --max-samples 100 --out " + quote(dir.file("m.model")) + " " +
            quote(dir.file("foreign.ply")),
        "features --in " + quote(dir.file("foreign.ply")) + " --out " + quote(dir.file("f.csv"))}) {
    CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.err.find("foreign.ply"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("300 (1 point)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("peduncle convert IN OUT --map FROM=TO"), std::string::npos) << r.err;
  }
}

TEST(Cli, BadInputExitsTwoAndNamesTheFile) {
  TempDir dir;
  CliRun missing = run("info " + quote(dir.file("missing.ply")));
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find(dir.file("missing.ply")), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("no such file"), std::string::npos) << missing.err;
  EXPECT_TRUE(missing.out.empty());

  test::writeBytes(dir.file("empty.pcd"), "");
  CliRun empty = run("info --json " + quote(dir.file("empty.pcd")));
  EXPECT_EQ(empty.code, 2);
  EXPECT_NE(empty.err.find("empty"), std::string::npos) << empty.err;

  test::writeBytes(dir.file("junk.ply"), "\x01\x02\x03 not a cloud");
  CliRun junk = run("convert " + quote(dir.file("junk.ply")) + " " + quote(dir.file("o.ply")));
  EXPECT_EQ(junk.code, 2);
  EXPECT_NE(junk.err.find("junk.ply"), std::string::npos) << junk.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("o.ply")));
}

TEST(Cli, UsageErrorsExitOne) {
  EXPECT_EQ(run("").code, 1);
  EXPECT_EQ(run("frobnicate").code, 1);
  EXPECT_EQ(run("info").code, 1);
  EXPECT_EQ(run("info a.ply --bogus").code, 1);
  TempDir dir;
  ASSERT_TRUE(core::writeCloud(dir.file("c.ply"), test::makeCloud(5, false)).ok());
  CliRun badMap = run("convert " + quote(dir.file("c.ply")) + " " + quote(dir.file("d.ply")) +
                      " --map 2=stalk");
  EXPECT_EQ(badMap.code, 1);
  EXPECT_NE(badMap.err.find("stalk"), std::string::npos);
  CliRun badExt = run("convert " + quote(dir.file("c.ply")) + " " + quote(dir.file("d.las")));
  EXPECT_EQ(badExt.code, 1);
  // Bad training values are usage errors that name their flag, not errors of the cloud.
  const std::string train =
      "train --out " + quote(dir.file("m.model")) + " " + quote(dir.file("c.ply"));
  for (const auto& [args, flag] : std::vector<std::pair<std::string, std::string>>{
           {" --gamma -1", "--gamma"}, {" --C 0", "--C"}, {" --kernel banana", "--kernel"}}) {
    CliRun bad = run(train + args);
    EXPECT_EQ(bad.code, 1) << args << ": " << bad.err;
    EXPECT_NE(bad.err.find(flag), std::string::npos) << bad.err;
    EXPECT_EQ(bad.err.find("c.ply"), std::string::npos) << bad.err;
  }
  CliRun badKernels =
      run("tune --out " + quote(dir.file("t")) + " --kernels foo " + quote(dir.file("c.ply")));
  EXPECT_EQ(badKernels.code, 1);
  EXPECT_NE(badKernels.err.find("--kernels: unknown kernel 'foo'"), std::string::npos)
      << badKernels.err;
  // A threshold that is not a number, and a fold count that cannot make folds, are refused
  // (they used to be accepted: NaN labelled nothing, --folds 1 silently ran 2).
  const std::string c = quote(dir.file("c.ply"));
  for (const auto& [args, flag] : std::vector<std::pair<std::string, std::string>>{
           {"predict --model m.model --in " + c + " --out o.ply --threshold nan", "--threshold"},
           {"cutpose --model m.model --threshold inf " + c, "--threshold"},
           {"tune --out " + quote(dir.file("t")) + " --folds 1 " + c, "--folds"}}) {
    CliRun bad = run(args);
    EXPECT_EQ(bad.code, 1) << args << ": " << bad.err;
    EXPECT_NE(bad.err.find(flag), std::string::npos) << bad.err;
  }
}

/// The subcommands `peduncle --help` lists (CLI11's "Subcommands:" section, one per line).
std::vector<std::string> listedSubcommands(const std::string& help) {
  std::vector<std::string> names;
  const auto at = help.find("Subcommands:");
  if (at == std::string::npos)
    return names;
  std::istringstream in(help.substr(at + std::string("Subcommands:").size()));
  std::string line;
  std::getline(in, line);  // rest of the heading line
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != ' ')
      break;
    std::istringstream words(line);
    std::string name;
    if (words >> name)
      names.push_back(name);
  }
  return names;
}

TEST(Cli, EverySubcommandHasHelp) {
  CliRun top = run("--help");
  ASSERT_EQ(top.code, 0) << top.err;
  const auto subs = listedSubcommands(top.out);
  // The list comes from the binary, so a new command is covered without editing this test;
  // the commands that exist today must be among them (or the parse above is broken).
  for (const char* known : {"info", "convert", "features", "train", "predict", "evaluate",
                            "generate", "stats", "tune", "reproduce"})
    EXPECT_NE(std::find(subs.begin(), subs.end(), known), subs.end()) << known << "\n" << top.out;
  for (const auto& sub : subs) {
    CliRun r = run(sub + " --help");
    EXPECT_EQ(r.code, 0) << sub << ": " << r.err;
    EXPECT_NE(r.out.find("Usage: "), std::string::npos) << sub << ": " << r.out;
    EXPECT_NE(r.out.find(" " + sub), std::string::npos) << sub << ": " << r.out;
    EXPECT_NE(r.out.find("--help"), std::string::npos) << sub << ": " << r.out;
    EXPECT_TRUE(r.err.empty()) << sub << ": " << r.err;
  }
}

}  // namespace
