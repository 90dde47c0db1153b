#include "coordinator/trace_store.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "proto/zlib_codec.h"

namespace ramone::coordinator {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

pb::Result WithTrace(const std::string& samples, const std::string& events) {
  pb::Result r;
  r.set_trace_file("trial_99_0.csv");  // the worker's own name: replaced
  pb::RobotTrace* t = r.mutable_trace();
  t->set_samples(wire::ZlibCompress(samples));
  t->set_events(wire::ZlibCompress(events));
  t->set_samples_size(samples.size());
  t->set_events_size(events.size());
  t->set_rows(2);
  t->set_row_stride(1);
  return r;
}

TEST(TraceStore, WritesBothFilesUnderTheCoordinatorsNamesAndDropsTheBytes) {
  const fs::path run = FreshDir("trace_store_run");
  const std::string samples = "t,hip_x\n0.000000,0\n0.001000,0.0004\n";
  const std::string events = "time_s,wall_s,event,actuator,value,detail\n1,,end,-1,0,completed\n";
  pb::Result r = WithTrace(samples, events);
  ASSERT_TRUE(StoreRobotTrace(run, 12, 1, &r));
  EXPECT_EQ(r.trace_file(), "robot-traces/trial_12_1.csv");
  EXPECT_EQ(Read(run / "robot-traces" / "trial_12_1.csv"), samples);
  EXPECT_EQ(Read(run / "robot-traces" / "trial_12_1_events.csv"), events);
  EXPECT_TRUE(r.trace().samples().empty());
  EXPECT_TRUE(r.trace().events().empty());
  EXPECT_EQ(r.trace().rows(), 2u);  // the counts stay
  EXPECT_EQ(r.trace().samples_size(), samples.size());
}

TEST(TraceStore, AResultWithoutATraceIsLeftAlone) {
  const fs::path run = FreshDir("trace_store_none");
  pb::Result r;
  r.set_trace_file("trial_1_0.csv");
  EXPECT_FALSE(StoreRobotTrace(run, 1, 0, &r));
  EXPECT_EQ(r.trace_file(), "trial_1_0.csv");
  EXPECT_FALSE(fs::exists(run / "robot-traces"));
}

TEST(TraceStore, ACorruptTraceThrowsAndWritesNothing) {
  const fs::path run = FreshDir("trace_store_corrupt");
  pb::Result r = WithTrace("a,b\n1,2\n", "end\n");
  r.mutable_trace()->set_events("not zlib");
  const pb::Result before = r;
  EXPECT_THROW(StoreRobotTrace(run, 3, 0, &r), std::runtime_error);
  EXPECT_EQ(r.SerializeAsString(), before.SerializeAsString());
  EXPECT_FALSE(fs::exists(run / "robot-traces" / "trial_3_0.csv"));
}

}  // namespace
}  // namespace ramone::coordinator
