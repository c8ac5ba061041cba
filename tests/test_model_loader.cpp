// Tests of the model loader: the default model, and the error messages for bad files
// (each written to a unique temporary directory from the default model's text).
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "ModelLoader.h"

using namespace crawlsim;
namespace fs = std::filesystem;

namespace {

const std::string kDefaultModel = CRAWLSIM_MODEL_DIR "/icub_crawler.lua";

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// 1-based line of the first occurrence of `needle`.
int lineOf(const std::string& text, const std::string& needle) {
  const std::size_t pos = text.find(needle);
  if (pos == std::string::npos) return -1;
  int line = 1;
  for (std::size_t i = 0; i < pos; ++i) line += text[i] == '\n';
  return line;
}

// A minimal locator of `name = value` fields in the model's Lua text, by dotted path
// ("contact.stiffness", "joints.elbow.kp"): an oracle independent of the Lua loader, and
// the way the tests edit the file (by field, not by literal numbers that get retuned).
// Each path component must occur exactly once (outside comments) within its parent table.
struct FieldSpan {
  std::size_t name = std::string::npos;   // first character of the key
  std::size_t value = std::string::npos;  // first character of the value
  std::size_t end = std::string::npos;    // one past the value (past '}' for a table)
};

bool isIdent(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

bool inComment(const std::string& t, std::size_t pos) {
  const std::size_t lineStart = t.rfind('\n', pos == 0 ? 0 : pos - 1);
  const std::size_t from = lineStart == std::string::npos ? 0 : lineStart + 1;
  return t.substr(from, pos - from).find("--") != std::string::npos;
}

std::size_t skipSpace(const std::string& t, std::size_t p) {
  while (p < t.size() && std::isspace(static_cast<unsigned char>(t[p]))) ++p;
  return p;
}

// The span of `key = value` inside [from, to); fails the test unless exactly one exists.
FieldSpan findKey(const std::string& t, const std::string& key, std::size_t from, std::size_t to) {
  FieldSpan found;
  int count = 0;
  for (std::size_t p = t.find(key, from); p != std::string::npos && p < to; p = t.find(key, p + 1)) {
    if (p > 0 && isIdent(t[p - 1])) continue;
    if (p + key.size() < t.size() && isIdent(t[p + key.size()])) continue;
    const std::size_t eq = skipSpace(t, p + key.size());
    if (eq >= t.size() || t[eq] != '=' || (eq + 1 < t.size() && t[eq + 1] == '=')) continue;
    if (inComment(t, p)) continue;
    if (++count > 1) break;
    found.name = p;
    found.value = skipSpace(t, eq + 1);
    if (t[found.value] == '{') {
      int depth = 0;
      std::size_t q = found.value;
      for (; q < t.size(); ++q) {
        if (t[q] == '{') ++depth;
        if (t[q] == '}' && --depth == 0) break;
      }
      found.end = q + 1;
    } else {
      std::size_t q = found.value;
      while (q < t.size() && t[q] != ',' && t[q] != '}' && t[q] != '\n' && t.compare(q, 2, "--") != 0) ++q;
      while (q > found.value && std::isspace(static_cast<unsigned char>(t[q - 1]))) --q;
      found.end = q;
    }
  }
  EXPECT_EQ(count, 1) << "field '" << key << "' must occur exactly once in its table";
  return count == 1 ? found : FieldSpan{};
}

FieldSpan findField(const std::string& t, const std::string& path) {
  std::size_t from = 0, to = t.size(), start = 0;
  FieldSpan f;
  while (true) {
    const std::size_t dot = path.find('.', start);
    f = findKey(t, path.substr(start, dot == std::string::npos ? std::string::npos : dot - start), from, to);
    if (dot == std::string::npos || f.name == std::string::npos) return f;
    from = f.value, to = f.end, start = dot + 1;
  }
}

double fieldNumber(const std::string& t, const std::string& path) {
  const FieldSpan f = findField(t, path);
  if (f.name == std::string::npos) return NAN;
  return std::stod(t.substr(f.value, f.end - f.value));
}

class ModelLoaderFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "crawlsim_model_test_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    text_ = readText(kDefaultModel);
    ASSERT_FALSE(text_.empty());
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // The default model with field `path`'s value replaced by `value`.
  std::string withValue(const std::string& path, const std::string& value) const {
    const FieldSpan f = findField(text_, path);
    if (f.name == std::string::npos) return text_;
    std::string t = text_;
    return t.replace(f.value, f.end - f.value, value);
  }
  // ... with the key of field `path` renamed to `key` (the value kept).
  std::string withKey(const std::string& path, const std::string& key) const {
    const FieldSpan f = findField(text_, path);
    if (f.name == std::string::npos) return text_;
    std::string t = text_;
    const std::size_t len = path.size() - (path.rfind('.') == std::string::npos ? 0 : path.rfind('.') + 1);
    return t.replace(f.name, len, key);
  }
  // ... with `code` inserted just before field `path`.
  std::string withBefore(const std::string& path, const std::string& code) const {
    const FieldSpan f = findField(text_, path);
    if (f.name == std::string::npos) return text_;
    std::string t = text_;
    return t.insert(f.name, code);
  }
  // ... without field `path` (and its comma).
  std::string without(const std::string& path) const {
    const FieldSpan f = findField(text_, path);
    if (f.name == std::string::npos) return text_;
    std::size_t end = skipSpace(text_, f.end);
    end = end < text_.size() && text_[end] == ',' ? end + 1 : f.end;
    std::string t = text_;
    return t.erase(f.name, end - f.name);
  }
  std::string write(const std::string& name, const std::string& content) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << content;
    return path;
  }
  // Loads `path` and returns the ModelError message ("" and a test failure if it loads).
  static std::string loadError(const std::string& path) {
    try {
      loadRobotModel(path);
    } catch (const ModelError& e) {
      std::printf("[ message  ] %s\n", e.what());
      return e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "expected ModelError, got another exception: " << e.what();
      return e.what();
    }
    ADD_FAILURE() << path << " loaded without error";
    return "";
  }
  static void expectContains(const std::string& msg, const std::string& part) {
    EXPECT_NE(msg.find(part), std::string::npos) << "message: " << msg << "\nlacks: " << part;
  }

  fs::path dir_;
  std::string text_;
};

}  // namespace

TEST(ModelLoader, DefaultModelLoads) {
  const RobotModel m = loadRobotModel(kDefaultModel);
  const std::string text = readText(kDefaultModel);
  EXPECT_EQ(m.name, "icub_crawler");
  EXPECT_EQ(m.source_file, kDefaultModel);
  // Total mass is the sum of the parts: torso pieces + two of each limb segment.
  const double parts = m.torso.pelvis_mass + m.torso.trunk_mass + m.torso.head_mass +
                       2 * (m.upper_arm.mass + m.forearm.mass) + 2 * (m.thigh.mass + m.shank.mass);
  EXPECT_NEAR(m.totalMass(), parts, 1e-12);
  // ... and the sum of the masses written in the file.
  double fileMass = fieldNumber(text, "torso.pelvis_mass") + fieldNumber(text, "torso.trunk_mass") +
                    fieldNumber(text, "torso.head_mass");
  for (const char* seg : {"upper_arm", "forearm", "thigh", "shank"})
    fileMass += 2 * fieldNumber(text, std::string(seg) + ".mass");
  EXPECT_NEAR(m.totalMass(), fileMass, 1e-12);
  EXPECT_GT(m.totalMass(), 15.0);  // an iCub, not a toy
  EXPECT_LT(m.totalMass(), 35.0);
  EXPECT_DOUBLE_EQ(m.torso.head_mass, fieldNumber(text, "torso.head_mass"));
  EXPECT_DOUBLE_EQ(m.upper_arm.length, fieldNumber(text, "upper_arm.length"));
  EXPECT_DOUBLE_EQ(m.forearm.com_fraction, fieldNumber(text, "forearm.com_fraction"));
  EXPECT_DOUBLE_EQ(m.contact.stiffness, fieldNumber(text, "contact.stiffness"));
  EXPECT_DOUBLE_EQ(m.contact.hand_offset, fieldNumber(text, "contact.hand_offset"));
  EXPECT_DOUBLE_EQ(m.torso.head_com.x, fieldNumber(text, "torso.head_com.x"));
  EXPECT_DOUBLE_EQ(m.torso.pelvis_com.x, fieldNumber(text, "torso.pelvis_com.x"));
  // Degrees are converted, and each joint kind is copied to both limbs of its girdle.
  const double deg = M_PI / 180;
  const char* kinds[2][3] = {{"shoulder_flex", "shoulder_abd", "elbow"}, {"hip_flex", "hip_abd", "knee"}};
  for (int n = 0; n < kNumLimbs; ++n) {
    const Limb l = limbAt(n);
    for (int j = 0; j < kJointsPerLimb; ++j) {
      const std::string kind = kinds[isArm(l) ? 0 : 1][j];
      const JointSpec& js = m.joint(l, static_cast<LimbJoint>(j));
      EXPECT_NEAR(js.min, fieldNumber(text, "joints." + kind + ".min_deg") * deg, 1e-12) << kind;
      EXPECT_NEAR(js.max, fieldNumber(text, "joints." + kind + ".max_deg") * deg, 1e-12) << kind;
      EXPECT_NEAR(js.posture, fieldNumber(text, "joints." + kind + ".posture_deg") * deg, 1e-12) << kind;
      EXPECT_DOUBLE_EQ(js.torque_limit, fieldNumber(text, "joints." + kind + ".torque_limit")) << kind;
      EXPECT_DOUBLE_EQ(js.kp, fieldNumber(text, "joints." + kind + ".kp")) << kind;
      EXPECT_DOUBLE_EQ(js.kd, fieldNumber(text, "joints." + kind + ".kd")) << kind;
    }
  }
  EXPECT_NEAR(m.joint(Limb::LeftArm, LimbJoint::Flex).min, -9.7 * deg, 1e-12);  // the Webots model's shoulder range
  EXPECT_NO_THROW(validateRobotModel(m));
}

TEST_F(ModelLoaderFiles, UnchangedCopyLoads) {
  const std::string path = write("copy.lua", text_);
  EXPECT_NEAR(loadRobotModel(path).totalMass(), loadRobotModel(kDefaultModel).totalMass(), 0.0);
}

TEST_F(ModelLoaderFiles, MissingFieldIsNamed) {
  const std::string path = write("missing.lua", without("torso.head_mass"));
  const std::string msg = loadError(path);
  expectContains(msg, path);
  expectContains(msg, "torso.head_mass");
  expectContains(msg, "missing");
}

TEST_F(ModelLoaderFiles, GravityIsRequiredAndChecked) {
  const std::string missing = write("nogravity.lua", without("gravity"));
  expectContains(loadError(missing), "gravity");
  const std::string zero = write("zerogravity.lua", withValue("gravity", "0"));
  const std::string msg = loadError(zero);
  expectContains(msg, "gravity");
  expectContains(msg, "must be in (0, 30");
}

TEST_F(ModelLoaderFiles, NegativeMassIsNamed) {
  const std::string path = write("negative.lua", withValue("upper_arm.mass", "-1"));
  const std::string msg = loadError(path);
  expectContains(msg, path);
  expectContains(msg, "upper_arm.mass");
  expectContains(msg, "> 0");
}

TEST_F(ModelLoaderFiles, RangeWithMinAboveMaxIsNamed) {
  const std::string path =
      write("range.lua", withValue("joints.shoulder_flex.min_deg", "120"));
  const std::string msg = loadError(path);
  expectContains(msg, path);
  expectContains(msg, "joints.shoulder_flex");
  expectContains(msg, "min_deg > max_deg");
}

// A typo'd extra field next to the correct one: unknown field, with the suggestion.
TEST_F(ModelLoaderFiles, UnknownFieldSuggestsNearestName) {
  const std::string path = write("unknown_extra.lua", withBefore("contact.stiffness", "stifness = 1, "));
  const std::string msg = loadError(path);
  expectContains(msg, path);
  expectContains(msg, "unknown field");
  expectContains(msg, "contact.stifness");
  expectContains(msg, "did you mean 'contact.stiffness'");
}

// The typo in place of the field (the usual mistake): the message must still point at the
// unknown field and suggest 'stiffness', not only say that 'stiffness' is missing.
TEST_F(ModelLoaderFiles, TypoInPlaceOfFieldIsReportedAsUnknown) {
  const std::string path = write("typo.lua", withKey("contact.stiffness", "stifness"));
  const std::string msg = loadError(path);
  expectContains(msg, path);
  expectContains(msg, "unknown field");
  expectContains(msg, "stifness");
  expectContains(msg, "'contact.stiffness'");
}

TEST_F(ModelLoaderFiles, UnknownTopLevelFieldIsReported) {
  const std::string path = write("top.lua", withBefore("torso", "torsoo = {},\n  "));
  const std::string msg = loadError(path);
  expectContains(msg, "unknown field 'torsoo'");
  expectContains(msg, "did you mean 'torso'");
}

TEST_F(ModelLoaderFiles, WrongTypeIsNamed) {
  const std::string path = write("type.lua", withValue("torso.head_mass", "\"heavy\""));
  const std::string msg = loadError(path);
  expectContains(msg, "torso.head_mass");
  expectContains(msg, "number");
}

TEST_F(ModelLoaderFiles, SyntaxErrorNamesFileAndLine) {
  const std::string broken = withValue("torso.head_mass", "= 1.5");
  const int line = lineOf(broken, "= = 1.5");
  ASSERT_GT(line, 1);
  const std::string path = write("syntax.lua", broken);
  const std::string msg = loadError(path);
  expectContains(msg, path + ":" + std::to_string(line) + ":");
}

TEST_F(ModelLoaderFiles, NonTableResultIsRejected) {
  for (const char* body : {"return 42\n", "return 'icub'\n", "return nil\n", "-- nothing returned\n"}) {
    const std::string path = write("scalar.lua", body);
    const std::string msg = loadError(path);
    expectContains(msg, path);
    expectContains(msg, "must return a table");
  }
}

TEST_F(ModelLoaderFiles, MissingFileIsReported) {
  const std::string path = (dir_ / "does_not_exist.lua").string();
  const std::string msg = loadError(path);
  expectContains(msg, path);
}

namespace crawlsim {
namespace {

// models/icub_crawler_palm.lua: the hand-made crawler (its `base`) with a palm, nothing else.
TEST(ModelLoader, ThePalmModelIsTheCrawlerWithAPalm) {
  const RobotModel base = loadRobotModel(kDefaultModel);
  const RobotModel palm = loadRobotModel(CRAWLSIM_MODEL_DIR "/icub_crawler_palm.lua");
  EXPECT_EQ(palm.name, "icub_crawler_palm");
  EXPECT_FALSE(base.contact.hasPalm());
  ASSERT_TRUE(palm.contact.hasPalm());
  EXPECT_DOUBLE_EQ(palm.contact.palm_length, 0.06);
  EXPECT_DOUBLE_EQ(palm.contact.hand_mass, 0.25);
  EXPECT_DOUBLE_EQ(palm.totalMass(), base.totalMass());  // the hand's mass is the forearm's
  EXPECT_DOUBLE_EQ(palm.contact.hand_radius, base.contact.hand_radius);
  EXPECT_DOUBLE_EQ(palm.contact.tangential_stiffness, base.contact.tangential_stiffness);
  for (int n = 0; n < kNumJoints; ++n) {
    EXPECT_DOUBLE_EQ(palm.joints[n].kp, base.joints[n].kp) << n;
    EXPECT_DOUBLE_EQ(palm.joints[n].posture, base.joints[n].posture) << n;
  }
}

TEST_F(ModelLoaderFiles, ADerivedModelReplacesOnlyTheFieldsItGives) {
  write("basecopy.lua", text_);
  const std::string path = write("derived.lua",
                                 "return { base = 'basecopy', name = 'derived',\n"
                                 "  contact = { palm_length = 0.05, hand_mass = 0.2 },\n"
                                 "  joints = { elbow = { kp = 99 } } }\n");
  const RobotModel b = loadRobotModel(kDefaultModel), d = loadRobotModel(path);
  EXPECT_EQ(d.name, "derived");
  EXPECT_EQ(d.source_file, path);
  EXPECT_DOUBLE_EQ(d.contact.palm_length, 0.05);
  EXPECT_DOUBLE_EQ(d.contact.hand_mass, 0.2);
  EXPECT_DOUBLE_EQ(d.contact.stiffness, b.contact.stiffness);  // a table's other fields stay
  for (Limb l : {Limb::LeftArm, Limb::RightArm}) {
    EXPECT_DOUBLE_EQ(d.joint(l, LimbJoint::Distal).kp, 99.0);
    EXPECT_DOUBLE_EQ(d.joint(l, LimbJoint::Distal).kd, b.joint(l, LimbJoint::Distal).kd);
    EXPECT_DOUBLE_EQ(d.joint(l, LimbJoint::Distal).max, b.joint(l, LimbJoint::Distal).max);
  }
  EXPECT_DOUBLE_EQ(d.totalMass(), b.totalMass());
}

TEST_F(ModelLoaderFiles, ABadBaseOrPalmIsNamed) {
  expectContains(loadError(write("nobase.lua", "return { base = 'no_such_model' }\n")), "field 'base': no model file");
  expectContains(loadError(write("numbase.lua", "return { base = 3 }\n")), "field 'base' must be a model name");
  write("basecopy.lua", text_);
  write("middle.lua", "return { base = 'basecopy' }\n");
  expectContains(loadError(write("chained.lua", "return { base = 'middle' }\n")), "one level only");
  expectContains(loadError(write("heavyhand.lua", "return { base = 'basecopy', contact = { palm_length = 0.06, hand_mass = 2 } }\n")),
                 "contact.hand_mass");
  expectContains(loadError(write("nohand.lua", "return { base = 'basecopy', contact = { palm_length = 0.06 } }\n")),
                 "contact.hand_mass");
  expectContains(loadError(write("negpalm.lua", "return { base = 'basecopy', contact = { palm_length = -1 } }\n")),
                 "contact.palm_length");
  expectContains(loadError(write("regularised.lua", "return { base = 'basecopy', contact = { palm_length = 0.06, hand_mass = 0.25, "
                                                   "tangential_stiffness = 0 } }\n")),
                 "needs contact.tangential_stiffness > 0");
  expectContains(loadError(write("typo.lua", "return { base = 'basecopy', contact = { palm_lenght = 0.06 } }\n")),
                 "palm_length");
}

}  // namespace
}  // namespace crawlsim
