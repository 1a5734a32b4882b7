// The JSON input layer: every error path is checked by its full message, since the message (file,
// pointer, reason) is the product a user sees.
#include "core/format.hpp"
#include "json/json_reader.hpp"
#include "json/json_text.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "support/errors.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test_support::ErrorOf;
using test_support::kNoError;

class JsonFiles : public test_support::ScratchTest {};

// ---------------------------------------------------------------------------------------------
// Helpers

TEST(JsonHelpers, PointerEscapingFollowsRfc6901) {
  EXPECT_EQ(EscapePointerToken("a/b~c"), "a~1b~0c");
  EXPECT_EQ(AppendPointer("/plant", "payload_mass_kg"), "/plant/payload_mass_kg");
  EXPECT_EQ(AppendPointer("", "~/"), "/~0~1");
  EXPECT_EQ(AppendPointer("/list", std::size_t{3}), "/list/3");
}

// ---------------------------------------------------------------------------------------------
// Loading and parsing

TEST_F(JsonFiles, LoadsAFile) {
  const std::string path = Write("ok.json", R"({"a": 1, "b": [true, "x"]})");
  EXPECT_EQ(LoadJsonFile(path), json::parse(R"({"a": 1, "b": [true, "x"]})"));
}

TEST_F(JsonFiles, MissingFileNamesTheFileAndTheSystemError) {
  const std::string path = Path("missing.json");
  EXPECT_EQ(ErrorOf([&] { LoadJsonFile(path); }),
            path + ":/: cannot open file: No such file or directory");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(path); }),
            path + ":/: cannot open file: No such file or directory");
}

TEST_F(JsonFiles, DirectoryIsNotAFile) {
  EXPECT_EQ(ErrorOf([&] { LoadJsonFile(dir_); }),
            dir_.string() + ":/: cannot open file: Is a directory");
}

TEST_F(JsonFiles, MalformedJsonNamesLineAndColumn) {
  const std::string path = Write("bad.json", "{\n  \"a\": 1,\n  \"b\": [1, 2,, 3]\n}\n");
  EXPECT_EQ(ErrorOf([&] { LoadJsonFile(path); }),
            path +
                ":/: malformed JSON at line 3, column 14: syntax error while parsing value - "
                "unexpected ','; expected '[', '{', or a literal");
}

TEST(JsonParse, LineAndColumnAgreeWithTheParserOwnCount) {
  // nlohmann counts the same position in its own message; ours is recomputed from the byte offset.
  try {
    [[maybe_unused]] const json parsed = json::parse("{\n  \"a\": 1,\n  \"b\": [1, 2,, 3]\n}\n");
    FAIL() << "parse should fail";
  } catch (const json::parse_error& error) {
    EXPECT_NE(std::string(error.what()).find("line 3, column 14"), std::string::npos);
  }
}

// Documents the parser refuses, each with its whole message: a table, one case a document.
struct ParseCase {
  std::string name;  // <what is refused>_<how>
  std::string text;
  std::string file;
  std::string expected;
};

std::vector<ParseCase> ParseCases() {
  const std::string digits = "1" + std::string(400, '0');
  return {
      // "é" is two bytes in UTF-8 but one column.
      {"ColumnsCountCharactersNotBytes", "{\"é\": x}", "u.json",
       "u.json:/: malformed JSON at line 1, column 7: syntax error while parsing value - "
       "invalid literal; last read: '\"é\": x'"},
      {"TruncatedDocumentPointsPastTheEnd_object", "{\"a\": 1", "t.json",
       "t.json:/: malformed JSON at line 1, column 8: syntax error while parsing object - "
       "unexpected end of input; expected '}'"},
      {"TruncatedDocumentPointsPastTheEnd_empty", "", "e.json",
       "e.json:/: malformed JSON at line 1, column 1: syntax error while parsing value - "
       "unexpected end of input; expected '[', '{', or a literal"},
      {"TrailingContentIsRefused", "{} x", "g.json",
       "g.json:/: malformed JSON at line 1, column 4: syntax error while parsing value - "
       "invalid literal; last read: '{} x'; expected end of input"},
      {"NanAndInfinityLiteralsAreRefused_nan", "{\"a\": NaN}", "n.json",
       "n.json:/: malformed JSON at line 1, column 7: syntax error while parsing value - "
       "invalid literal; last read: '\"a\": N'"},
      {"NanAndInfinityLiteralsAreRefused_minus_infinity", "{\"a\": -Infinity}", "i.json",
       "i.json:/: malformed JSON at line 1, column 8: syntax error while parsing value - "
       "invalid number; expected digit after '-'; last read: '-I'"},
      {"CommentsAreRefused", "{\"a\": 1 // note\n}", "c.json",
       "c.json:/: malformed JSON at line 1, column 9: syntax error while parsing object - "
       "invalid literal; last read: '1 /'; expected '}'"},
      {"NumberOverflowingADoubleIsRefused_1e400", "{\"plant\": {\"m\": 1e400}}", "o.json",
       "o.json:/plant/m: number out of range at line 1, column 21: number overflow parsing "
       "'1e400'"},
      {"NumberOverflowingADoubleIsRefused_minus_1e999", "[0, -1e999]", "o.json",
       "o.json:/1: number out of range at line 1, column 10: number overflow parsing '-1e999'"},
      // Below the smallest double a literal read as 0: a range check then said "got 0".
      {"NumberUnderflowingADoubleIsRefused_1e_400", "{\"plant\": {\"m\": 1e-400}}", "o.json",
       "o.json:/plant/m: number 1e-400 underflows: it is below the smallest double (about "
       "4.9e-324) and would be read as 0"},
      {"NumberUnderflowingADoubleIsRefused_minus_0_5e_324", "[-0.5e-324]", "o.json",
       "o.json:/0: number -0.5e-324 underflows: it is below the smallest double (about "
       "4.9e-324) and would be read as 0"},
      // An integer literal of 400 digits is no double either.
      {"NumberOverflowingADoubleIsRefused_400_digits", "{\"n\": " + digits + "}", "o.json",
       "o.json:/n: number out of range at line 1, column 407: number overflow parsing '" + digits +
           "'"},
      {"DuplicateKeyNamesPointerLineAndColumn_nested",
       "{\n  \"plant\": {\"m\": 1,\n    \"m\": 2}\n}", "d.json",
       "d.json:/plant/m: duplicate key 'm' at line 3, column 5"},
      // Keys inside strings and arrays before the duplicate must not confuse the location.
      {"DuplicateKeyNamesPointerLineAndColumn_after_strings",
       R"({"a": [{"k": "x\"y:"}, {"k": 1}], "b": {"c": 1, "c": 2}})", "d.json",
       "d.json:/b/c: duplicate key 'c' at line 1, column 49"},
      {"DuplicateKeyNamesPointerLineAndColumn_in_an_array", R"([1, {"x": 0, "x": 0}])", "d.json",
       "d.json:/1/x: duplicate key 'x' at line 1, column 14"},
  };
}

class JsonParseRefusal : public ::testing::TestWithParam<ParseCase> {};

TEST_P(JsonParseRefusal, NamesTheFilePointerLineAndColumn) {
  const ParseCase& c = GetParam();
  EXPECT_EQ(ErrorOf([&] { ParseJson(c.text, c.file); }), c.expected);
}

INSTANTIATE_TEST_SUITE_P(Table, JsonParseRefusal, ::testing::ValuesIn(ParseCases()),
                         [](const ::testing::TestParamInfo<ParseCase>& param_info) {
                           return param_info.param.name;
                         });

TEST(JsonParse, NumberOverflowingADoubleIsRefused) {
  // Refused: the ParseCases above. 2^64 is a double (rounded).
  EXPECT_EQ(ParseJson("[18446744073709551616]", "o.json")[0].get<double>(), 18446744073709551616.0);
  // The smallest subnormal is a double; below it is refused (the ParseCases above), but a zero
  // written with an exponent is zero.
  EXPECT_EQ(ParseJson("[4.9e-324]", "o.json")[0].get<double>(), 4.9e-324);
  EXPECT_EQ(ParseJson("[3e-324]", "o.json")[0].get<double>(), 4.9e-324);  // rounds up to it
  EXPECT_TRUE(std::signbit(ParseJson("[-0.0e-400]", "o.json")[0].get<double>()));
  EXPECT_EQ(ParseJson("[0e999]", "o.json")[0].get<double>(), 0.0);
}

// -0 keeps its sign where the value is a double, and range checks see it as zero.
TEST(JsonParse, NegativeZero) {
  const json doc = ParseJson(R"({"a": -0.0, "b": -0, "c": 0})", "z.json");
  EXPECT_TRUE(std::signbit(doc["a"].get<double>()));
  EXPECT_EQ(doc["b"].get<double>(), 0.0);
  JsonReader reader(doc, "z.json");
  EXPECT_EQ(ErrorOf([&] { reader.Positive("a", reader.Number("a")); }),
            "z.json:/a: must be > 0, got -0");
  EXPECT_EQ(reader.NonNegative("b", reader.Number("b")), 0.0);
  EXPECT_EQ(reader.Integer<int>("a"), 0);
}

TEST(JsonParse, DuplicateKeyNamesPointerLineAndColumn) {
  // Refused: the ParseCases above. The same key in different objects is fine.
  EXPECT_NO_THROW(ParseJson(R"({"a": {"k": 1}, "b": {"k": 2}})", "d.json"));
}

TEST(JsonParse, NestingUpToTheLimitIsAccepted) {
  const std::string text = std::string(64, '[') + std::string(64, ']');
  EXPECT_NO_THROW(ParseJson(text, "deep.json"));
}

// "/t/t/.../t": the pointer of the container one level too deep.
std::string RepeatedPointer(const std::string& token, int count) {
  std::string pointer;
  for (int i = 0; i < count; ++i) pointer += "/" + token;
  return pointer;
}

TEST(JsonParse, DeepNestingIsRefusedWithoutRecursion) {
  const std::string over = std::string(65, '[') + std::string(65, ']');
  EXPECT_EQ(ErrorOf([&] { ParseJson(over, "deep.json"); }),
            "deep.json:" + RepeatedPointer("0", 64) +
                ": JSON nested deeper than 64 levels at line 1, column 65");
  // Hostile input: a million brackets, unterminated, and 100 000 well-formed levels of objects.
  const std::string hostile(1'000'000, '[');
  EXPECT_EQ(ErrorOf([&] { ParseJson(hostile, "deep.json"); }),
            "deep.json:" + RepeatedPointer("0", 64) +
                ": JSON nested deeper than 64 levels at line 1, column 65");
  std::string objects;
  for (int i = 0; i < 70; ++i) objects += "{\"k\":\n";
  EXPECT_EQ(ErrorOf([&] { ParseJson(objects, "deep.json"); }),
            "deep.json:" + RepeatedPointer("k", 64) +
                ": JSON nested deeper than 64 levels at line 65, column 1");
  std::string closed;
  for (int i = 0; i < 100'000; ++i) closed += "{\"a\":";
  closed += "1" + std::string(100'000, '}');
  EXPECT_EQ(ErrorOf([&] { ParseJson(closed, "deep.json"); }),
            "deep.json:" + RepeatedPointer("a", 64) +
                ": JSON nested deeper than 64 levels at line 1, column 321");
}

// The same through files: the loaded one, a parent (named itself), and a parent that is a device.
TEST_F(JsonFiles, HostileFilesAreRefusedWithTheirName) {
  const std::string deep = Write("deep.json", "{\"plant\": " + std::string(100'000, '[') + "}");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(deep); }),
            deep + ":/plant" + RepeatedPointer("0", 63) +
                ": JSON nested deeper than 64 levels at line 1, column 74");
  const std::string child = Write("child.json", R"({"extends": "deep.json", "a": 1})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(child); }),
            deep + ":/plant" + RepeatedPointer("0", 63) +
                ": JSON nested deeper than 64 levels at line 1, column 74");
  // A 17 MiB string value is stopped at 16 MiB (read, not allocated beyond one buffer past the
  // limit); an endless device is refused before a byte is read: only regular files are read.
  const std::string big = Write("big.json", "{\"s\": \"" + std::string(17 << 20, 'x') + "\"}");
  const std::string uses_big = Write("uses-big.json", R"({"extends": "big.json"})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(uses_big); }), big + ":/: file is larger than 16 MiB");
  const std::string zero = Write("zero.json", R"({"extends": "/dev/zero"})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(zero); }),
            zero + ":/extends: cannot open '/dev/zero': not a regular file (a device)");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument("/dev/zero"); }),
            "/dev/zero:/: cannot open file: not a regular file (a device)");
}

TEST(JsonParse, ValueCountIsLimited) {
  std::string numbers = "[0";
  for (std::size_t i = 1; i + 1 < kMaxJsonValues; ++i) numbers += ",0";
  EXPECT_EQ(ParseJson(numbers + "]", "n.json").size(), kMaxJsonValues - 1);  // + the array
  EXPECT_EQ(ErrorOf([&] { ParseJson(numbers + ",0]", "n.json"); }),
            "n.json:/999999: more than 1000000 JSON values in one document");
  EXPECT_EQ(ErrorOf([&] { ParseJson(numbers + ",{}]", "n.json"); }),
            "n.json:/999999: more than 1000000 JSON values in one document");
}

TEST_F(JsonFiles, OversizedFileIsRefused) {
  std::string big(kMaxJsonFileBytes + 1, ' ');
  big.front() = '0';
  const std::string path = Write("big.json", big);
  EXPECT_EQ(ErrorOf([&] { LoadJsonFile(path); }), path + ":/: file is larger than 16 MiB");
}

// ---------------------------------------------------------------------------------------------
// extends

TEST_F(JsonFiles, ExtendsMergesPerRfc7386) {
  const std::string base = Write("base.json", R"({
    "plant": {"m": 0.73, "l": 0.32, "ship": {"a": 1, "b": 2}},
    "list": [1, 2, 3], "drop": 5, "controller": "smc"})");
  const std::string child = Write("child.json", R"({
    "extends": "base.json",
    "plant": {"m": 1.4, "ship": {"b": null, "c": 3}},
    "list": [9], "drop": null})");
  const JsonDocument document = LoadJsonDocument(child);
  // Objects merge, arrays replace, null deletes, "extends" is consumed.
  EXPECT_EQ(document.root, json::parse(R"({
    "plant": {"m": 1.4, "l": 0.32, "ship": {"a": 1, "c": 3}},
    "list": [9], "controller": "smc"})"));
  EXPECT_EQ(document.file, child);
  EXPECT_EQ(document.SourceOf("/plant/m"), child);
  EXPECT_EQ(document.SourceOf("/plant/l"), base);
  EXPECT_EQ(document.SourceOf("/plant/ship/a"), base);
  EXPECT_EQ(document.SourceOf("/plant/ship/c"), child);
  EXPECT_EQ(document.SourceOf("/list"), child);
  EXPECT_EQ(document.SourceOf("/list/0"), child);
  EXPECT_EQ(document.SourceOf("/controller"), base);
}

TEST_F(JsonFiles, ExtendsListAppliesInOrderAndChainsRecursively) {
  const std::string grand = Write("common/grand.json", R"({"a": 1, "b": 1, "c": 1, "d": 1})");
  const std::string first =
      Write("common/first.json", R"({"extends": "grand.json", "b": 2, "c": 2})");
  const std::string second = Write("second.json", R"({"c": 3})");
  const std::string top =
      Write("dir/top.json", R"({"extends": ["../common/first.json", "../second.json"], "d": 4})");
  const JsonDocument document = LoadJsonDocument(top);
  EXPECT_EQ(document.root, json::parse(R"({"a": 1, "b": 2, "c": 3, "d": 4})"));
  EXPECT_EQ(document.SourceOf("/a"), grand);
  EXPECT_EQ(document.SourceOf("/b"), fs::path(first).lexically_normal().string());
  EXPECT_EQ(document.SourceOf("/c"), fs::path(second).lexically_normal().string());
  EXPECT_EQ(document.SourceOf("/d"), top);
}

TEST_F(JsonFiles, DiamondIsNotACycle) {
  Write("d.json", R"({"x": 1})");
  Write("b.json", R"({"extends": "d.json", "b": 1})");
  Write("c.json", R"({"extends": "d.json", "c": 1})");
  const std::string a = Write("a.json", R"({"extends": ["b.json", "c.json"]})");
  EXPECT_EQ(LoadJsonDocument(a).root, json::parse(R"({"x": 1, "b": 1, "c": 1})"));
}

TEST_F(JsonFiles, NullInAFileWithoutExtendsMeansAbsent) {
  const std::string path = Write("n.json", R"({"a": null, "b": {"c": null, "d": [null]}})");
  EXPECT_EQ(LoadJsonDocument(path).root, json::parse(R"({"b": {"d": [null]}})"));
}

TEST_F(JsonFiles, MissingExtendsTargetNamesTheExtendingFile) {
  const std::string child = Write("child.json", R"({"extends": "nope.json"})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(child); }),
            child + ":/extends: cannot open 'nope.json': No such file or directory");
  Write("ok.json", "{}");
  const std::string list = Write("list.json", R"({"extends": ["ok.json", "gone.json"]})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(list); }),
            list + ":/extends/1: cannot open 'gone.json': No such file or directory");
}

TEST_F(JsonFiles, MalformedParentNamesTheParent) {
  const std::string parent = Write("parent.json", "{\"a\": }");
  const std::string child = Write("child.json", R"({"extends": "parent.json"})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(child); }),
            parent +
                ":/: malformed JSON at line 1, column 7: syntax error while parsing value - "
                "unexpected '}'; expected '[', '{', or a literal");
}

TEST_F(JsonFiles, ExtendsCycleIsReported) {
  const std::string a = Write("a.json", R"({"extends": "b.json"})");
  const std::string b = Write("b.json", R"({"extends": "a.json"})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(a); }),
            b + ":/extends: cycle in extends: " + a + " -> " + b + " -> " + a);
  const std::string self = Write("self.json", R"({"extends": "./self.json"})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(self); }),
            self + ":/extends: cycle in extends: " + self + " -> " + self);
}

TEST_F(JsonFiles, ExtendsChainDepthIsLimited) {
  // f0 extends f1 ... extends fN: kMaxExtendsDepth files above the loaded one are allowed.
  auto make_chain = [&](int files) {
    for (int i = 0; i < files; ++i) {
      // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on literal + std::string chains.
      std::string text = "{";
      if (i + 1 < files) {
        text += "\"extends\": \"f";
        text += std::to_string(i + 1);
        text += ".json\", ";
      }
      text += "\"v\": ";
      text += std::to_string(i);
      text += "}";
      std::string name = "f";
      name += std::to_string(i);
      name += ".json";
      Write(name, text);
    }
  };
  make_chain(kMaxExtendsDepth + 1);
  EXPECT_EQ(LoadJsonDocument(Path("f0.json")).root, json::parse(R"({"v": 0})"));
  scratch_.Clear();
  make_chain(kMaxExtendsDepth + 2);
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(Path("f0.json")); }),
            Path("f32.json") + ":/extends: extends chain deeper than 32 files");
}

// 200 files: refused at the documented limit, named at the file that would go one deeper, with
// no more than kMaxExtendsDepth nested resolutions.
TEST_F(JsonFiles, LongExtendsChainIsRefusedAtTheLimit) {
  for (int i = 0; i < 200; ++i) {
    std::string text = "{\"extends\": \"f";
    text += std::to_string(i + 1);
    text += ".json\"}";
    std::string name = "f";
    name += std::to_string(i);
    name += ".json";
    Write(name, text);
  }
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(Path("f0.json")); }),
            Path("f32.json") + ":/extends: extends chain deeper than 32 files");
}

// A cycle closed through a list entry deeper down names every file on it, in order.
TEST_F(JsonFiles, LongerCycleThroughAListNamesTheWholeCycle) {
  const std::string a = Write("a.json", R"({"extends": ["x.json", "b.json"]})");
  Write("x.json", R"({"v": 1})");
  const std::string b = Write("b.json", R"({"extends": "c.json"})");
  const std::string c = Write("c.json", R"({"extends": ["x.json", "./a.json"]})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(a); }),
            c + ":/extends/1: cycle in extends: " + a + " -> " + b + " -> " + c + " -> " + a);
}

TEST_F(JsonFiles, ExtendsOfTheWrongTypeIsRefused) {
  const std::string number = Write("n.json", R"({"extends": 3})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(number); }),
            number + ":/extends: extends must be a file name or a list of file names, got number");
  const std::string element = Write("e.json", R"({"extends": ["n.json", {"x": 1}]})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(element); }),
            element + ":/extends/1: expected a file name, got object");
  const std::string empty = Write("empty.json", R"({"extends": ""})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(empty); }), empty + ":/extends: empty file name");
}

TEST_F(JsonFiles, NamedResourcesGoThroughTheHook) {
  const std::string shipped = Write("shipped/c1-waves.json", R"({"duration_s": 100})");
  const std::string mine = Write("mine.json", R"({"extends": "c1-waves", "seed": 7})");
  LoadOptions options;
  options.resolve_name = [&](std::string_view name) -> std::optional<fs::path> {
    if (name == "c1-waves") return fs::path(shipped);
    return std::nullopt;
  };
  const JsonDocument document = LoadJsonDocument(mine, options);
  EXPECT_EQ(document.root, json::parse(R"({"duration_s": 100, "seed": 7})"));
  EXPECT_EQ(document.SourceOf("/duration_s"), shipped);

  const std::string typo = Write("typo.json", R"({"extends": "c1-wave"})");
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(typo, options); }),
            typo + ":/extends: unknown name 'c1-wave': not a .json path and not a shipped file");
  // Without a hook a bare name is a relative path.
  EXPECT_EQ(ErrorOf([&] { LoadJsonDocument(mine); }),
            mine + ":/extends: cannot open 'c1-waves': No such file or directory");
}

// ---------------------------------------------------------------------------------------------
// --set

json SetBase() {
  return json::parse(R"({"plant": {"m": 0.73, "ship": {"a": 1}}, "list": [1, 2, 3], "name": "x"})");
}

TEST(SetOverride, ValuesParseAsJsonOrFallBackToAString) {
  json doc = SetBase();
  ApplySetOverride(doc, "/plant/m=1.4");
  EXPECT_EQ(doc["plant"]["m"], json(1.4));
  ApplySetOverride(doc, "/plant/n=3");
  EXPECT_TRUE(doc["plant"]["n"].is_number_integer());
  ApplySetOverride(doc, "/flag=true");
  EXPECT_EQ(doc["flag"], json(true));
  ApplySetOverride(doc, "/list=[4, 5]");
  EXPECT_EQ(doc["list"], json::parse("[4, 5]"));
  ApplySetOverride(doc, R"(/plant/ship={"b": 2})");  // replaces, does not merge
  EXPECT_EQ(doc["plant"]["ship"], json::parse(R"({"b": 2})"));
  ApplySetOverride(doc, R"(/name="1.4")");
  EXPECT_EQ(doc["name"], json("1.4"));
  ApplySetOverride(doc, "/name=asmc");
  EXPECT_EQ(doc["name"], json("asmc"));
  ApplySetOverride(doc, "/name=a=b");  // split at the first '='
  EXPECT_EQ(doc["name"], json("a=b"));
  ApplySetOverride(doc, "/name=");
  EXPECT_EQ(doc["name"], json(""));
  ApplySetOverride(doc, "/name=[1,");  // not JSON: a string
  EXPECT_EQ(doc["name"], json("[1,"));
}

TEST(SetOverride, ArraysEscapesAndNull) {
  json doc = SetBase();
  ApplySetOverride(doc, "/list/1=20");
  ApplySetOverride(doc, "/list/-=4");
  EXPECT_EQ(doc["list"], json::parse("[1, 20, 3, 4]"));
  ApplySetOverride(doc, "/a~1b=1");
  ApplySetOverride(doc, "/a~0b=2");
  EXPECT_EQ(doc["a/b"], json(1));
  EXPECT_EQ(doc["a~b"], json(2));
  ApplySetOverride(doc, "/plant/m=null");  // deletes, as in a merge patch
  EXPECT_FALSE(doc["plant"].contains("m"));
}

TEST(SetOverride, BadAssignmentsAreReported) {
  json doc = SetBase();
  const std::vector<std::pair<std::string, std::string>> cases = {
      // assignment, message
      {"plant", "--set:/: expected /json/pointer=value, got 'plant'"},
      {"=1",
       "--set:/: empty JSON pointer: expected /json/pointer=value, e.g. "
       "/plant/payload_mass_kg=1.4"},
      {"plant/m=1", "--set:plant/m: a JSON pointer must start with '/'"},
      {"/a~2b=1",
       "--set:/a~2b: invalid escape '~2' in JSON pointer (use ~0 for '~' and ~1 for '/')"},
      {"/a~=1", "--set:/a~: invalid escape '~' in JSON pointer (use ~0 for '~' and ~1 for '/')"},
      {"/plnt/m=1", "--set:/plnt/m: '/plnt' does not exist (did you mean '/plant'?)"},
      {"/plant/new/m=1", "--set:/plant/new/m: '/plant/new' does not exist"},
      {"/plant/m/x=1", "--set:/plant/m/x: '/plant/m' is a number, not an object or an array"},
      {"/list/x=1", "--set:/list/x: '/list' is an array and 'x' is not an index"},
      {"/list/01=1", "--set:/list/01: '/list' is an array and '01' is not an index"},
      {"/list/3=1", "--set:/list/3: index 3 is out of range for '/list' (size 3)"},
      {R"(/plant={"k": 1, "k": 2})",
       "--set:/plant/k: in the value: duplicate key 'k' at line 1, column 10"},
      {"/plant/m=1e400",
       "--set:/plant/m: in the value: number out of range at line 1, column 5: number "
       "overflow parsing '1e400'"},
  };
  for (const auto& [assignment, message] : cases) {
    SCOPED_TRACE(assignment);
    EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, assignment); }), message);
  }
  json scalar = 3;
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(scalar, "/a=1"); }),
            "--set:/a: the document is a number, not an object or an array");
  // The document is untouched by the failed overrides.
  EXPECT_EQ(doc, SetBase());
}

TEST(SetOverride, DeepValuesAreRefused) {
  json doc = SetBase();
  const std::string deep = std::string(63, '[') + std::string(63, ']');
  EXPECT_NO_THROW(ApplySetOverride(doc, "/x=" + deep));
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/plant/x=" + deep); }),
            "--set:/plant/x: value would be nested deeper than 64 levels");
  // 100 000 levels in the value: the parser stops at the limit (the pointer continues the
  // assignment's); 100 000 tokens in the pointer: refused before the document is walked.
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/plant/x=" + std::string(100'000, '[')); }),
            "--set:/plant/x" + RepeatedPointer("0", 64) +
                ": in the value: JSON nested deeper than 64 levels at line 1, column 65");
  const std::string long_pointer = RepeatedPointer("plant", 100'000);
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, long_pointer + "=1"); }),
            "--set:" + long_pointer + ": value would be nested deeper than 64 levels");
  EXPECT_EQ(doc["plant"], SetBase()["plant"]);
}

TEST(SetOverride, HostileAssignments) {
  json doc = SetBase();
  // Overlong: refused as a whole, without echoing it.
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/name=" + std::string(kMaxJsonFileBytes, 'x')); }),
            "--set:/: assignment is longer than 16 MiB");
  // A 1 MB string is a string; quoted back in a message it is clipped.
  ApplySetOverride(doc, "/name=" + std::string(1 << 20, 'y'));
  EXPECT_EQ(doc["name"].get_ref<const std::string&>().size(), std::size_t{1} << 20);
  const std::string unparsable = "/plant/" + std::string(1 << 20, 'k');
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, unparsable); }),
            "--set:/: expected /json/pointer=value, got '/plant/" + std::string(93, 'k') +
                "...' (1048583 bytes)");
  // An index past size_t, a negative one, "-" anywhere but the end.
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/list/99999999999999999999=1"); }),
            "--set:/list/99999999999999999999: '/list' is an array and '99999999999999999999' is "
            "not an index");
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/list/-1=1"); }),
            "--set:/list/-1: '/list' is an array and '-1' is not an index");
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/list/-/x=1"); }),
            "--set:/list/-/x: '/list' is an array and '-' is not an index");
  // Escapes: "~01" is "~1" (a '~' then '1'), not '/'; the empty token is the member "".
  ApplySetOverride(doc, "/~01=3");
  EXPECT_EQ(doc["~1"], json(3));
  ApplySetOverride(doc, "/=4");
  EXPECT_EQ(doc[""], json(4));
  ApplySetOverride(doc, "/plant/ship/a=NaN");  // not JSON: the string, refused later as a number
  EXPECT_EQ(doc["plant"]["ship"]["a"], json("NaN"));
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/plant/m=-1e999"); }),
            "--set:/plant/m: in the value: number out of range at line 1, column 6: number "
            "overflow parsing '-1e999'");
  ApplySetOverride(doc, "/plant/m=-0.0");
  EXPECT_TRUE(std::signbit(doc["plant"]["m"].get<double>()));
}

// A missing member of an object with more than 10 000 members gets no suggestion: a hostile
// object with a million members would otherwise cost a million edit-distance tables.
TEST(SetOverride, NoSuggestionsAmongTensOfThousandsOfMembers) {
  json doc = json::object();
  for (int i = 0; i < 20'000; ++i) doc["k" + std::to_string(i)] = i;
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(doc, "/k1x/a=1"); }),
            "--set:/k1x/a: '/k1x' does not exist");
  json small = {{"plant", 1}, {"plane", 2}};
  EXPECT_EQ(ErrorOf([&] { ApplySetOverride(small, "/plants/a=1"); }),
            "--set:/plants/a: '/plants' does not exist (did you mean '/plant'?)");
}

TEST_F(JsonFiles, SetOverrideOnADocumentRecordsItsSource) {
  const std::string path = Write("s.json", R"({"plant": {"m": 0.73, "l": 0.32}})");
  JsonDocument document = LoadJsonDocument(path);
  ApplySetOverride(document, "/plant/m=\"heavy\"");
  EXPECT_EQ(document.SourceOf("/plant/m"), "--set");
  EXPECT_EQ(document.SourceOf("/plant/l"), path);
  JsonReader reader(document);
  JsonReader plant = reader.Object("plant");
  EXPECT_EQ(ErrorOf([&] { plant.Number("m"); }), "--set:/plant/m: expected a number, got string");
}

// ---------------------------------------------------------------------------------------------
// Merge rules and patches from another document

LoadOptions RulesOptions() {
  LoadOptions options;
  options.rules = MergeRules{{"/patch"}, {"/variant/kind"}};
  return options;
}

TEST_F(JsonFiles, PatchMembersKeepTheirNullsAcrossExtends) {
  const std::string base = Write("base.json", R"({"patch": {"a": 1, "b": 2}, "other": {"x": 1}})");
  const std::string child = Write("child.json", R"({"extends": "base.json",
    "patch": {"a": null, "c": null, "d": {"e": null}}, "other": {"x": null}})");
  const JsonDocument document = LoadJsonDocument(child, RulesOptions());
  EXPECT_EQ(document.root, json::parse(R"({"patch": {"a": null, "b": 2, "c": null,
                                            "d": {"e": null}}, "other": {}})"));
  EXPECT_EQ(document.SourceOf("/patch/a"), child);
  EXPECT_EQ(document.SourceOf("/patch/b"), base);
  // Without the rule the same files are plain RFC 7386.
  EXPECT_EQ(LoadJsonDocument(child).root, json::parse(R"({"patch": {"b": 2, "d": {}},
                                                          "other": {}})"));
  // --set follows the document's rules; the patch member itself is deleted by null.
  JsonDocument set = LoadJsonDocument(child, RulesOptions());
  ApplySetOverride(set, "/patch/b=null");
  EXPECT_TRUE(set.root["patch"]["b"].is_null());
  EXPECT_EQ(set.SourceOf("/patch/b"), "--set");
  ApplySetOverride(set, "/patch=null");
  EXPECT_FALSE(set.root.contains("patch"));
}

TEST_F(JsonFiles, ChangingADiscriminatorReplacesItsObject) {
  const std::string base =
      Write("base.json", R"({"variant": {"kind": "a", "a_key": 1, "shared": 2}, "keep": 1})");
  const std::string same = Write("same.json", R"({"extends": "base.json",
    "variant": {"kind": "a", "shared": 3}})");
  EXPECT_EQ(LoadJsonDocument(same, RulesOptions()).root["variant"],
            json::parse(R"({"kind": "a", "a_key": 1, "shared": 3})"));
  const std::string other = Write("other.json", R"({"extends": "base.json",
    "variant": {"kind": "b", "b_key": 4}})");
  const JsonDocument document = LoadJsonDocument(other, RulesOptions());
  EXPECT_EQ(document.root, json::parse(R"({"variant": {"kind": "b", "b_key": 4}, "keep": 1})"));
  EXPECT_EQ(document.SourceOf("/variant"), other);
  EXPECT_EQ(document.SourceOf("/keep"), base);
  // A parent without the discriminator is merged into.
  Write("fragment.json", R"({"variant": {"b_key": 5}})");
  const std::string user =
      Write("user.json", R"({"extends": "fragment.json", "variant": {"kind": "b"}})");
  EXPECT_EQ(LoadJsonDocument(user, RulesOptions()).root["variant"],
            json::parse(R"({"kind": "b", "b_key": 5})"));
  // --set: another value drops the siblings, the same value keeps them.
  JsonDocument set = LoadJsonDocument(base, RulesOptions());
  ApplySetOverride(set, "/variant/kind=\"a\"");
  EXPECT_EQ(set.root["variant"].size(), 3u);
  ApplySetOverride(set, "/variant/kind=b");
  EXPECT_EQ(set.root["variant"], json::parse(R"({"kind": "b"})"));
  EXPECT_EQ(set.SourceOf("/variant/kind"), "--set");
  EXPECT_EQ(set.SourceOf("/variant"), base);
}

TEST_F(JsonFiles, PatchFromAnotherDocumentIsLocatedThere) {
  const std::string target_file = Write("target.json", R"({"alpha": 3, "beta": [1, 2]})");
  JsonDocument target = LoadJsonDocument(target_file);
  const std::map<std::string, std::string, std::less<>> sources = {{"/overrides", "s.json"},
                                                                   {"/overrides/beta/1", "--set"}};
  ApplyMergePatch(target, json::parse(R"({"alpha": null, "beta": [5, 6], "gamma": {"d": 1}})"),
                  sources, "/overrides", "fallback.json");
  EXPECT_EQ(target.root, json::parse(R"({"beta": [5, 6], "gamma": {"d": 1}})"));
  auto location = [&](const std::string& pointer) {
    const SourceLocation l = target.LocationOf(pointer);
    return l.file + ":" + l.pointer;
  };
  EXPECT_EQ(location("/beta/0"), "s.json:/overrides/beta/0");
  EXPECT_EQ(location("/beta/1"), "--set:/overrides/beta/1");
  EXPECT_EQ(location("/gamma/d"), "s.json:/overrides/gamma/d");
  JsonReader reader(target);
  EXPECT_EQ(ErrorOf([&] { reader.String("beta"); }),
            "s.json:/overrides/beta: expected a string, got array");
  // The null deleted alpha, a key this reader never asked for: named where the patch wrote it.
  EXPECT_EQ(ErrorOf([&] { reader.Finish(); }), "s.json:/overrides/alpha: unknown key 'alpha'");
  EXPECT_EQ(reader.Number("alpha", 7.0), 7.0);
  EXPECT_EQ(ErrorOf([&] { reader.Finish(); }), "s.json:/overrides/gamma: unknown key 'gamma'");
  // A patch built in code is depth-checked before the recursive merge.
  json deep = 1;
  for (int i = 0; i < 100'000; ++i) deep = json{{"a", std::move(deep)}};
  EXPECT_EQ(ErrorOf([&] { ApplyMergePatch(target, deep, sources, "/overrides", "f.json"); }),
            "f.json:/overrides: nested deeper than 64 levels");
}

// ---------------------------------------------------------------------------------------------
// JsonReader

const json& PlantDoc() {
  static const json doc = json::parse(R"({
    "plant": {"payload_mass_kg": 0.73, "rope_length_m": 0.32, "count": 3, "whole": 2.0,
              "half": 2.5, "big": 300, "negative": -1, "flag": true, "name": "smc",
              "vector": [1, 2.5, -3], "pair": [1, 2], "mixed": [1, "two"], "nothing": null},
    "impacts": [{"time_s": 50}, {"time_s": 70}],
    "bad_impacts": [{"time_s": 1}, 2],
    "labels": ["a", "b"],
    "a/b": {"~": 1}
  })");
  return doc;
}

TEST(JsonReader, NullableMembersAreNulloptOrTheirValue) {
  JsonReader plant = JsonReader(PlantDoc(), "harsh.json").Object("plant");
  EXPECT_EQ(plant.NumberOrNull("payload_mass_kg"), 0.73);
  EXPECT_EQ(plant.NumberOrNull("nothing"), std::nullopt);
  EXPECT_EQ(plant.StringOrNull("name"), "smc");
  EXPECT_EQ(ErrorOf([&] { (void)plant.NumberOrNull("name"); }),
            "harsh.json:/plant/name: expected a number or null, got string");
  EXPECT_EQ(ErrorOf([&] { (void)plant.StringOrNull("flag"); }),
            "harsh.json:/plant/flag: expected a string or null, got boolean");
  EXPECT_EQ(ErrorOf([&] { (void)plant.NumberOrNull("absent"); }),
            "harsh.json:/plant: missing required key 'absent'");
}

TEST(JsonReader, ReadsTypedValuesAndDefaults) {
  JsonReader root(PlantDoc(), "harsh.json");
  JsonReader plant = root.Object("plant");
  EXPECT_EQ(plant.pointer(), "/plant");
  EXPECT_EQ(plant.Number("payload_mass_kg"), 0.73);
  EXPECT_EQ(plant.Number("count"), 3.0);  // integers are numbers
  EXPECT_EQ(plant.Number("absent", 9.5), 9.5);
  EXPECT_EQ(plant.Integer("count"), 3);
  EXPECT_EQ(plant.Integer<int>("whole"), 2);  // an integral double is an integer
  EXPECT_EQ(plant.Integer<int>("absent_int", 5), 5);
  EXPECT_TRUE(plant.Bool("flag"));
  EXPECT_FALSE(plant.Bool("absent_flag", false));
  EXPECT_EQ(plant.String("name"), "smc");
  EXPECT_EQ(plant.String("absent_name", "dflt"), "dflt");
  EXPECT_EQ(plant.Enum("name", {"smc", "asmc"}), "smc");
  EXPECT_EQ(plant.Enum("absent_law", {"smc", "asmc"}, "asmc"), "asmc");
  EXPECT_EQ(plant.Numbers("vector"), (std::vector<double>{1, 2.5, -3}));
  EXPECT_EQ(plant.NumberArray<2>("pair"), (std::array<double, 2>{1, 2}));
  EXPECT_EQ(root.Strings("labels"), (std::vector<std::string>{"a", "b"}));
  EXPECT_FALSE(root.OptionalObject("absent_object").has_value());
  std::vector<double> times;
  for (JsonReader impact : root.Objects("impacts")) times.push_back(impact.Number("time_s"));
  EXPECT_EQ(times, (std::vector<double>{50, 70}));
  EXPECT_EQ(root.Raw("a/b"), json::parse(R"({"~": 1})"));
  EXPECT_TRUE(plant.Has("rope_length_m"));
  EXPECT_FALSE(plant.Has("rope"));
}

TEST(JsonReader, RootMustBeAnObject) {
  const json list = json::array();
  EXPECT_EQ(ErrorOf([&] { JsonReader(list, "list.json"); }),
            "list.json:/: expected an object, got array");
}

TEST(JsonReader, MissingRequiredKey) {
  JsonReader root(PlantDoc(), "harsh.json");
  JsonReader plant = root.Object("plant");
  EXPECT_EQ(ErrorOf([&] { plant.Number("rope_length"); }),
            "harsh.json:/plant: missing required key 'rope_length'");
  EXPECT_EQ(ErrorOf([&] { root.Object("controller"); }),
            "harsh.json:/: missing required key 'controller'");
}

TEST(JsonReader, WrongTypes) {
  JsonReader root(PlantDoc(), "harsh.json");
  JsonReader plant = root.Object("plant");
  // In this order, on the same two readers: each read, and the message it gives.
  const std::vector<std::pair<std::function<void()>, std::string>> cases = {
      {[&] { plant.Number("name"); }, "harsh.json:/plant/name: expected a number, got string"},
      {[&] { plant.Number("nothing", 1.0); },
       "harsh.json:/plant/nothing: expected a number, got null"},
      {[&] { plant.Bool("name"); }, "harsh.json:/plant/name: expected a boolean, got string"},
      {[&] { plant.String("flag"); }, "harsh.json:/plant/flag: expected a string, got boolean"},
      {[&] { plant.Object("vector"); }, "harsh.json:/plant/vector: expected an object, got array"},
      {[&] { root.Objects("plant"); },
       "harsh.json:/plant: expected an array of objects, got object"},
      {[&] { root.Objects("bad_impacts"); },
       "harsh.json:/bad_impacts/1: expected an object, got number"},
      {[&] { plant.Numbers("name"); },
       "harsh.json:/plant/name: expected an array of numbers, got string"},
      {[&] { plant.Numbers("mixed"); }, "harsh.json:/plant/mixed/1: expected a number, got string"},
      {[&] { plant.Strings("vector"); },
       "harsh.json:/plant/vector/0: expected a string, got number"},
      {[&] { root.Object("a/b").Number("~"); }, kNoError},
      {[&] { root.Object("a/b").String("~"); },
       "harsh.json:/a~1b/~0: expected a string, got number"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("read " + std::to_string(i));
    EXPECT_EQ(ErrorOf(cases[i].first), cases[i].second);
  }
}

TEST(JsonReader, ArraySizes) {
  JsonReader plant = JsonReader(PlantDoc(), "harsh.json").Object("plant");
  EXPECT_EQ(ErrorOf([&] { plant.Numbers("pair", 3); }),
            "harsh.json:/plant/pair: expected an array of 3 numbers, got 2 elements");
  EXPECT_EQ(ErrorOf([&] { plant.NumberArray<1>("pair"); }),
            "harsh.json:/plant/pair: expected an array of 1 numbers, got 2 elements");
  EXPECT_EQ(ErrorOf([&] { plant.NumberArray<3>("flag"); }),
            "harsh.json:/plant/flag: expected an array of 3 numbers, got boolean");
}

TEST(JsonReader, Integers) {
  JsonReader plant = JsonReader(PlantDoc(), "harsh.json").Object("plant");
  EXPECT_EQ(ErrorOf([&] { plant.Integer("half"); }),
            "harsh.json:/plant/half: expected an integer, got 2.5");
  EXPECT_EQ(ErrorOf([&] { plant.Integer("name"); }),
            "harsh.json:/plant/name: expected an integer, got string");
  EXPECT_EQ(ErrorOf([&] { plant.Integer<std::int8_t>("big"); }),
            "harsh.json:/plant/big: expected an integer in [-128, 127], got 300");
  EXPECT_EQ(ErrorOf([&] { plant.Integer<std::uint32_t>("negative"); }),
            "harsh.json:/plant/negative: expected an integer in [0, 4294967295], got -1");
  const json huge = json::parse(R"({"u": 18446744073709551615, "f": 1e19})");
  JsonReader reader(huge, "h.json");
  EXPECT_EQ(ErrorOf([&] { reader.Integer("u"); }),
            "h.json:/u: expected an integer in [-9223372036854775808, 9223372036854775807], got "
            "18446744073709551615");
  EXPECT_EQ(ErrorOf([&] { reader.Integer("f"); }),
            "h.json:/f: expected an integer in [-9223372036854775808, 9223372036854775807], got "
            "1e+19");
}

TEST(JsonReader, EnumListsTheAllowedValues) {
  const json doc = json::parse(R"({"law": "asmx", "other": "zzz", "number": 1})");
  JsonReader reader(doc, "g.json");
  EXPECT_EQ(ErrorOf([&] {
              reader.Enum("law", {"smc", "asmc", "pid"});
            }),
            "g.json:/law: expected one of 'smc', 'asmc', 'pid', got 'asmx' (did you mean 'asmc'?)");
  EXPECT_EQ(ErrorOf([&] {
              reader.Enum("other", {"smc", "asmc"});
            }),
            "g.json:/other: expected one of 'smc', 'asmc', got 'zzz'");
  EXPECT_EQ(ErrorOf([&] { reader.Enum("number", {"smc"}); }),
            "g.json:/number: expected a string, got number");
}

TEST(JsonReader, RangeMessages) {
  const json doc = json::parse(R"({"plant": {"payload_mass_kg": -1, "ratio": 2, "gap": -0.5}})");
  JsonReader plant = JsonReader(doc, "harsh.json").Object("plant");
  EXPECT_EQ(ErrorOf([&] { plant.Positive("payload_mass_kg", plant.Number("payload_mass_kg")); }),
            "harsh.json:/plant/payload_mass_kg: must be > 0, got -1");
  EXPECT_EQ(ErrorOf([&] { plant.NonNegative("gap", plant.Number("gap")); }),
            "harsh.json:/plant/gap: must be >= 0, got -0.5");
  EXPECT_EQ(ErrorOf([&] { plant.InRange("ratio", plant.Number("ratio"), 0, 1); }),
            "harsh.json:/plant/ratio: must be in [0, 1], got 2");
  EXPECT_EQ(plant.InRange("ratio", 0.5, 0, 1), 0.5);
  EXPECT_EQ(plant.Positive("absent", 0.25), 0.25);
  EXPECT_EQ(ErrorOf([&] { plant.Positive("absent", 0.0); }),
            "harsh.json:/plant/absent: must be > 0, got 0");
  const double m = -1;
  EXPECT_EQ(ErrorOf([&] {
              plant.Require(m > 0, "payload_mass_kg", "must be > 0, got " + FormatNumber(m));
            }),
            "harsh.json:/plant/payload_mass_kg: must be > 0, got -1");
  EXPECT_EQ(ErrorOf([&] { plant.Fail(ParameterError("ratio", "must not exceed 1")); }),
            "harsh.json:/plant/ratio: must not exceed 1");
}

TEST(JsonReader, FinishReportsUnknownKeysWithSuggestions) {
  const json doc = json::parse(R"({
    "plant": {"pay_load_mass_kg": 1.4, "rope_length_m": 0.2},
    "description": "skipped"})");
  JsonReader root(doc, "harsh.json");
  root.Skip("description");
  JsonReader plant = root.Object("plant");
  plant.Number("payload_mass_kg", 0.73);
  plant.Number("rope_length_m");
  EXPECT_EQ(ErrorOf([&] { plant.Finish(); }),
            "harsh.json:/plant/pay_load_mass_kg: unknown key 'pay_load_mass_kg' (did you mean "
            "'payload_mass_kg'?)");
  // The root's Finish covers the sub-objects reached through it.
  EXPECT_EQ(ErrorOf([&] { root.Finish(); }),
            "harsh.json:/plant/pay_load_mass_kg: unknown key 'pay_load_mass_kg' (did you mean "
            "'payload_mass_kg'?)");
}

TEST(JsonReader, FinishWithoutSuggestionAndInPointerOrder) {
  const json doc = json::parse(R"({"plant": {"pay_load": 1}, "zzz": 1, "aaa": {"x": 1}})");
  JsonReader root(doc, "harsh.json");
  JsonReader plant = root.Object("plant");
  plant.Number("payload_mass_kg", 0.73);
  EXPECT_EQ(ErrorOf([&] { plant.Finish(); }), "harsh.json:/plant/pay_load: unknown key 'pay_load'");
  // "/aaa" (an object never read) comes before "/plant/pay_load" and "/zzz".
  EXPECT_EQ(ErrorOf([&] { root.Finish(); }), "harsh.json:/aaa: unknown key 'aaa'");
}

TEST(JsonReader, FinishPassesWhenEverythingWasRead) {
  JsonReader root(PlantDoc(), "harsh.json");
  for (const std::string& key : root.Keys()) root.Skip(key);
  EXPECT_NO_THROW(root.Finish());
  JsonReader other(PlantDoc(), "harsh.json");
  JsonReader impacts = other.Objects("impacts").at(1);
  EXPECT_EQ(ErrorOf([&] { impacts.Finish(); }),
            "harsh.json:/impacts/1/time_s: unknown key 'time_s'");
}

TEST_F(JsonFiles, ReaderMessagesNameTheFileThatSetTheValue) {
  const std::string base =
      Write("base.json", R"({"plant": {"payload_mass_kg": 0.73, "rope_lenght_m": 0.32}})");
  const std::string harsh =
      Write("harsh.json", R"({"extends": "base.json", "plant": {"payload_mass_kg": -1}})");
  const JsonDocument document = LoadJsonDocument(harsh);
  JsonReader root(document);
  JsonReader plant = root.Object("plant");
  EXPECT_EQ(ErrorOf([&] { plant.Positive("payload_mass_kg", plant.Number("payload_mass_kg")); }),
            harsh + ":/plant/payload_mass_kg: must be > 0, got -1");
  // A missing key is reported against the file that was loaded.
  EXPECT_EQ(ErrorOf([&] { plant.Number("rope_length_m"); }),
            harsh + ":/plant: missing required key 'rope_length_m'");
  // An unknown key is reported against the file that wrote it.
  EXPECT_EQ(ErrorOf([&] { root.Finish(); }),
            base +
                ":/plant/rope_lenght_m: unknown key 'rope_lenght_m' (did you mean "
                "'rope_length_m'?)");
}

// A null deletes a member, and it is refused as an unknown key when the reader does not know the
// key (a misspelt null deletes nothing it meant to), named in the file or --set that wrote it.
TEST_F(JsonFiles, NullForAKeyTheReaderDoesNotKnowIsAnUnknownKey) {
  const std::string base = Write("base.json", R"({"plant": {"rope_length_m": 0.32}})");
  const std::string child = Write("child.json", R"({"extends": "base.json",
      "plant": {"rope_length_m": null, "payload_mas_kg": null}})");
  JsonDocument document = LoadJsonDocument(child);
  EXPECT_EQ(document.root, json::parse(R"({"plant": {}})"));
  JsonReader root(document);
  JsonReader plant = root.Object("plant");
  EXPECT_EQ(plant.Number("rope_length_m", 0.5), 0.5);
  (void)plant.Has("payload_mass_kg");  // Has makes a key known too (ship keys of other models)
  EXPECT_EQ(ErrorOf([&] { root.Finish(); }),
            child +
                ":/plant/payload_mas_kg: unknown key 'payload_mas_kg' (did you mean "
                "'payload_mass_kg'?)");

  // Named in the parent that wrote it; a known key deleted there is fine.
  Write("parent.json", R"({"plant": {"rope_length_m": null, "zz": null}})");
  const std::string grandchild = Write("grandchild.json", R"({"extends": "parent.json"})");
  const JsonDocument inherited = LoadJsonDocument(grandchild);
  JsonReader inherited_root(inherited);
  EXPECT_EQ(inherited_root.Object("plant").Number("rope_length_m", 0.5), 0.5);
  EXPECT_EQ(ErrorOf([&] { inherited_root.Finish(); }),
            Path("parent.json") + ":/plant/zz: unknown key 'zz'");

  // --set: the pointer of the assignment.
  JsonDocument set = LoadJsonDocument(base);
  ApplySetOverride(set, "/plant/rope_lenght_m=null");
  JsonReader set_root(set);
  EXPECT_EQ(set_root.Object("plant").Number("rope_length_m"), 0.32);
  EXPECT_EQ(ErrorOf([&] { set_root.Finish(); }),
            "--set:/plant/rope_lenght_m: unknown key 'rope_lenght_m' (did you mean "
            "'rope_length_m'?)");

  // Below an object no reader reached (a whole unknown member), the member itself is reported.
  const std::string nested = Write("nested.json", R"({"plnt": {"zz": null}})");
  const JsonDocument nested_document = LoadJsonDocument(nested);
  JsonReader nested_root(nested_document);
  EXPECT_EQ(ErrorOf([&] { nested_root.Finish(); }), nested + ":/plnt: unknown key 'plnt'");
}

}  // namespace
}  // namespace cranebench

namespace cranebench {
namespace {

// AppendNewMember builds the object operator[] builds (same members, same order, same text).
TEST(AppendNewMember, IsOperatorBracketWithoutTheSearch) {
  nlohmann::ordered_json appended, indexed = nlohmann::ordered_json::object();
  for (int i = 0; i < 2000; ++i) {
    const std::string key = "w" + std::to_string(i) + ".start_s";
    const nlohmann::ordered_json value =
        i % 3 == 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(0.5 * i);
    AppendNewMember(appended, key, value);
    indexed[key] = value;
  }
  EXPECT_EQ(appended.dump(), indexed.dump());
  EXPECT_EQ(appended.at("w1999.start_s"), 999.5);
}

}  // namespace
}  // namespace cranebench
