// The headless filmstrip (CI): a PNG of the reference motion's key frames.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "lsps/sim/filmstrip.hpp"

namespace lsps::sim {
namespace {

TEST(Filmstrip, HeadlessReferenceMotionWritesAPng) {
  OneLegStandRunner runner;
  FilmstripOptions o;
  o.mode = FilmstripMode::kHeadless;
  o.frames = 5;
  o.output_png = ::testing::TempDir() + "nao_reference_filmstrip.png";
  const FilmstripResult r = write_reference_filmstrip(runner, o);
  ASSERT_TRUE(r.ok) << r.message;
  std::ifstream png(o.output_png, std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GE(r.episode.right_foot_min_m, 0.02);
}

}  // namespace
}  // namespace lsps::sim
