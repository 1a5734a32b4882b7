// Inputs found by the libFuzzer targets of tests/fuzz/ (README.md there), each reduced to the
// smallest case and checked by the full message the reader must give instead of the failure the
// fuzzer saw.
#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"
#include "json/json_document.hpp"
#include "scenarios/reader/scenario.hpp"
#include "scenarios/reader/sweep_file.hpp"
#include "support/errors.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

using nlohmann::json;

using test_support::ErrorOf;

// fuzz_set_override, crash-793e027d: a --set value that does not parse as JSON is taken as a
// plain string, raw bytes included. Bytes that are not UTF-8 made a document nlohmann::json cannot
// serialize (type_error 316 from dump()), so `run` failed when it wrote the resolved scenario into
// the trace attributes, and a sweep when it hashed its bases, instead of refusing the input.
TEST(FuzzRegressions, SetValueThatIsNotUtf8IsRefused) {
  json doc = {{"a", 1}};
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/a=x\xF0("); }),
            "--set:/a: the value is not valid UTF-8 (byte 0xF0 at offset 1)");
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/a=\xC0\xAF"); }),  // overlong '/'
            "--set:/a: the value is not valid UTF-8 (byte 0xC0 at offset 0)");
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/a=\xED\xA0\x80"); }),  // surrogate
            "--set:/a: the value is not valid UTF-8 (byte 0xED at offset 0)");
  EXPECT_EQ(doc, json({{"a", 1}}));
  // Valid UTF-8 still passes as a plain string, and the document serializes.
  ApplySetOverride(doc, "/a=Gr\xC3\xBC\xC3\x9F \xE2\x82\xAC \xF0\x9F\x9A\xA2");
  EXPECT_EQ(doc.dump(), "{\"a\":\"Gr\xC3\xBC\xC3\x9F \xE2\x82\xAC \xF0\x9F\x9A\xA2\"}");
}

// The same bytes in the pointer would become an object key.
TEST(FuzzRegressions, SetPointerThatIsNotUtf8IsRefused) {
  json doc = json::object();
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/k\xFF=1"); }),
            "--set:/: the JSON pointer is not valid UTF-8 (byte 0xFF at offset 2)");
  EXPECT_EQ(doc, json::object());
}

// Through the loader, as `cranebench run --set` reaches it.
TEST(FuzzRegressions, ScenarioSetOverrideThatIsNotUtf8IsRefused) {
  const std::string c1 = (ShippedDataDir() / "c1-waves.json").string();
  EXPECT_EQ(ErrorOf([&] { (void)LoadScenario(c1, {"/description=\xF0"}); }),
            "--set:/description: the value is not valid UTF-8 (byte 0xF0 at offset 0)");
}

// Found by reading the sweep loader for the fuzz targets, confirmed by fuzz_sweep on this input:
// a "scale" axis whose pointer holds an array index beyond size_t made json::contains throw
// out_of_range 404 out of LoadSweep instead of the loader's "does not exist" error.
TEST(FuzzRegressions, ScaleAxisWithHugeArrayIndexIsAnInputError) {
  const test_support::ScratchDir dir;
  const std::string file =
      dir.Write("sweep.json", R"({"base": "c1-waves", "axes": [{"pointer": )"
                              R"("/controllers/99999999999999999999", "operation": "scale", )"
                              R"("values": [2]}]})");
  EXPECT_EQ(ErrorOf([&] { (void)LoadSweep(file); }),
            file +
                ":/axes/0/pointer: '/controllers/99999999999999999999' does not exist in "
                "base 'c1-waves' (a 'scale' axis multiplies the base's value)");
}

// fuzz_gain_set, crash-a50d6fc8: a bare extends name (no '/', no ".json") longer than NAME_MAX
// made the shipped-name lookup throw std::filesystem::filesystem_error ("File name too long") out
// of the loader. It is an unknown name like any other; the same lookup serves scenarios, and a bare
// gain-set name is checked the same way.
class LongNames : public test_support::ScratchTest {
 protected:
  // The message may shorten a long name; its start, the pointer and the reason are what matter.
  void ExpectUnknownName(const std::string& file, const std::string& kind,
                         const std::string& message) const {
    const std::string start = file + ":/extends: unknown " + kind + " '" + name_.substr(0, 40);
    const std::string end = " (shipped: ";
    EXPECT_EQ(message.rfind(start, 0), 0u) << message;
    EXPECT_NE(message.find(end, start.size()), std::string::npos) << message;
    EXPECT_LT(message.size(), 1000u) << message;  // the name is clipped
  }

  const std::string name_ = std::string(300, 'n');  // NAME_MAX is 255 on Linux
};

TEST_F(LongNames, GainSetExtendsIsAnUnknownName) {
  const std::string file = Write("g.json", R"({"extends": ")" + name_ + R"("})");
  ExpectUnknownName(file, "gain set", ErrorOf([&] { (void)LoadGainSet(file); }));
}

TEST_F(LongNames, ScenarioExtendsIsAnUnknownName) {
  const std::string file = Write("s.json", R"({"extends": ")" + name_ + R"("})");
  ExpectUnknownName(file, "shipped scenario", ErrorOf([&] { (void)LoadScenario(file); }));
}

TEST_F(LongNames, BareGainSetIsUnknown) {
  const std::string message = ErrorOf([&] { (void)LoadGainSet(name_); });
  EXPECT_EQ(message.rfind("<input>:/: unknown gain set '" + name_.substr(0, 40), 0), 0u) << message;
}

}  // namespace
}  // namespace cranebench
