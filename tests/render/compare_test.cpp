// Footage comparison: masks, their intersection over union on shapes with a known answer, the
// footage list, and image files that cannot be read.
#include "render/compare.hpp"
#include "render/image_io.hpp"
#include "support.hpp"

#include "core/error.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace slosh;
using namespace slosh::render;

namespace {
Mask rectangle(int w, int h, int x0, int x1, int y0, int y1) {
  Mask m(static_cast<std::size_t>(w) * h, 0);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) m[static_cast<std::size_t>(y) * w + x] = 1;
  return m;
}
}  // namespace

TEST_CASE("Two 10 x 10 squares overlapping by half have an IoU of one third", "[render]") {
  const Overlap o = overlap(rectangle(20, 10, 0, 10, 0, 10), rectangle(20, 10, 5, 15, 0, 10));
  CHECK(o.intersection == 50);
  CHECK(o.united == 150);
  CHECK(o.iou == Approx(1.0 / 3.0));
  CHECK(overlap(rectangle(20, 10, 0, 10, 0, 10), rectangle(20, 10, 0, 10, 0, 10)).iou == 1.0);
  CHECK(overlap(rectangle(20, 10, 0, 5, 0, 10), rectangle(20, 10, 10, 15, 0, 10)).iou == 0.0);
  CHECK(overlap(Mask(200, 0), Mask(200, 0)).iou == 1.0);  // both empty: they agree
}

TEST_CASE("Mask rules: dark and bright by luma, key by colour distance", "[render]") {
  Image img(3, 1, {255, 255, 255, 255});
  std::uint8_t* dark = img.pixel(0, 0);
  dark[0] = 20, dark[1] = 40, dark[2] = 120;  // dyed water, luma 0.14
  std::uint8_t* mid = img.pixel(1, 0);
  mid[0] = mid[1] = mid[2] = 128;  // luma 0.502
  CHECK(footage_mask(img, parse_mask_rule("dark:0.5")) == Mask{1, 0, 0});
  CHECK(footage_mask(img, parse_mask_rule("bright:0.5")) == Mask{0, 1, 1});
  CHECK(footage_mask(img, parse_mask_rule("key:142878:0.1")) == Mask{1, 0, 0});
  CHECK(footage_mask(img, parse_mask_rule("key:#ffffff:0.01")) == Mask{0, 0, 1});
  CHECK(describe(parse_mask_rule("key:142878:0.1")) == "key:142878:0.1");
  CHECK_THROWS_AS(parse_mask_rule("grey:0.5"), InputError);
  CHECK_THROWS_AS(parse_mask_rule("dark:2"), InputError);
  CHECK_THROWS_AS(parse_mask_rule("key:12345:0.1"), InputError);
}

TEST_CASE("A PNG written is read back pixel for pixel, and no temporary file stays", "[render]") {
  Image img(7, 5, {10, 20, 30, 255});
  img.pixel(3, 2)[0] = 200;
  const std::string path = test::temp_dir() + "/round.png";
  write_png(path, img);
  CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
  const Image back = read_image(path);
  REQUIRE(back.width == 7);
  REQUIRE(back.height == 5);
  CHECK(back.rgba == img.rgba);
}

TEST_CASE("Footage that cannot be read is an input error naming the file", "[render]") {
  const std::string missing = test::temp_dir() + "/none.png";
  CHECK_THROWS_WITH(read_image(missing), Catch::Contains("none.png") && Catch::Contains("cannot be opened"));
  const std::string text = test::write_temp("text.png", "not an image at all");
  CHECK_THROWS_WITH(read_image(text), Catch::Contains("text.png") && Catch::Contains("neither PNG nor JPEG"));
  const std::string jpeg = test::write_temp("cut.jpg", std::string("\xff\xd8\xff\xe0\x00\x10JFIF\x00", 11));
  CHECK_THROWS_WITH(read_image(jpeg), Catch::Contains("cut.jpg") && Catch::Contains("not a readable JPEG"));
  // A PNG cut in half.
  Image img(64, 64, {1, 2, 3, 255});
  for (std::size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = static_cast<std::uint8_t>(i * 7919 % 251);
  const std::string whole = test::temp_dir() + "/whole.png";
  write_png(whole, img);
  std::ifstream in(whole, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const std::string half = test::write_temp("half.png", bytes.substr(0, bytes.size() / 2));
  CHECK_THROWS_WITH(read_image(half), Catch::Contains("half.png") && Catch::Contains("not a readable PNG"));
}

TEST_CASE("The footage list is file,time rows resolved beside the CSV", "[render]") {
  const std::string csv = test::write_temp("footage.csv", "file,time\n# comment\nshot-1.png,0.5\n/abs/shot-2.jpg, 0.75\n");
  const auto frames = read_footage_csv(csv);
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].file == test::temp_dir() + "/shot-1.png");
  CHECK(frames[0].time == 0.5);
  CHECK(frames[1].file == "/abs/shot-2.jpg");
  CHECK(frames[1].time == 0.75);
  CHECK_THROWS_WITH(read_footage_csv(test::write_temp("bad.csv", "name,t\n")), Catch::Contains("bad.csv:1") && Catch::Contains("file,time"));
  CHECK_THROWS_WITH(read_footage_csv(test::write_temp("bad2.csv", "file,time\na.png,soon\n")), Catch::Contains("bad2.csv:2"));
}
