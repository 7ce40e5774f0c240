// The reader's document tree (io/yaml_tree.hpp): the fast scanner of the subset skymbd writes
// gives the same tree as yaml-cpp's parser, node for node and mark for mark, or declines; the
// marks are yaml-cpp's; a node of a list item is not used after the next item is read; and a
// large generated model reads back equal.
#include "io/model_io.hpp"
#include "io/yaml_tree.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace skymbd {
namespace {

using io::yaml::Node;
using io::yaml::Tree;

const std::string kSource = SKYMBD_SOURCE_DIR;

// true when the fast scanner takes the text; then its tree must be yaml-cpp's
bool fastAndSame(const std::string& text) {
  Tree fast, slow;
  const bool taken = io::yaml::fastTree(text, fast);
  if (!taken) {
    EXPECT_EQ(fast.numNodes(), 0u);
    return false;
  }
  io::yaml::buildTree(text, slow);
  EXPECT_EQ(io::yaml::treeDifference(fast, slow), "") << text.substr(0, 400);
  return true;
}

std::string fileText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(YamlTree, FastScannerTakesWhatSkymbdWrites) {
  EXPECT_TRUE(fastAndSame(io::writeModelYaml(io::makeChain(50))));
  EXPECT_TRUE(fastAndSame(io::writeModelYaml(io::makeSpringChain(20, 1e5, 1.0))));
  EXPECT_TRUE(fastAndSame(io::writeModelYaml(io::makeFourbar())));
  EXPECT_TRUE(fastAndSame(io::writeModelYaml(io::makeChain6Split())));
}

TEST(YamlTree, FastScannerAgreesWithYamlCppOrDeclines) {
  const std::vector<std::pair<std::string, bool>> cases = {
      // (text, whether the fast scanner takes it)
      {"a: 1\n", true},
      {"a: 1", true},
      {"# c\n\n  # d\na: [1, 2]  # e\nb: {x: 1, y: [], z: {}}\n", true},
      {"bodies:\n  - {name: a, mass: 1}\n  # between\n\n  - [1, 2]\n  - foo\nz: null\n", true},
      {"bodies:\n    - {name: a}\n    - {name: b}\njoints: []\n", true},
      {"null: 1\nNULL: [null, Null, ~x]\n", false},  // '~' is outside the subset
      {"null: 1\nNULL: [null, Null, nulls]\n", true},
      {"a: [ 1 ,2 , -3.5e+2, .inf ]\n", true},
      {"a: [[[[1]]], {b: {c: [d]}}]\n", true},
      {"a: -\n", false},
      {"a: [-]\n", false},
      {"a:\n", false},                       // a null value
      {"a:\nb: 1\n", false},
      {"a: 1\n  b: 2\n", false},             // a continuation line
      {"a: x y\n", false},                   // a scalar with a blank
      {"a: \"x\"\n", false},                 // quotes
      {"a: &x 1\nb: *x\n", false},           // anchors
      {"a: !!str 1\n", false},               // tags
      {"a:\t1\n", false},                    // tabs
      {"a: 1\r\nb: 2\r\n", false},           // carriage returns
      {"a: 1 # c\r\nb: 2\n", false},
      {"---\na: 1\n", false},
      {"a: 1\n...\n", false},
      {"a: 1\n---\nb: 2\n", false},
      {"a: [1, 2,]\n", false},               // a trailing comma
      {"a: [1,\n 2]\n", false},              // a flow list over two lines
      {"a: {b:1}\n", false},
      {"a: {b : 1}\n", false},
      {"a: [b: 1]\n", false},
      {"a: 1#c\n", false},
      {"a: [1]#c\n", false},
      {"a:b\n", false},
      {"- 1\n- 2\n", false},
      {"bodies:\n- {name: a}\n", false},     // a list at the key's indentation
      {"bodies:\n  - {name: a}\n   - {name: b}\n", false},
      {"bodies:\n  - {name: a}\n  -\n", false},
      {"bodies:\n  - - 1\n", false},
      {"bodies:\n  - a: 1\n", false},
      {"  a: 1\n", false},
      {"", false},
      {"# only a comment\n", false},
      {"\xef\xbb\xbf" "a: 1\n", false},      // a byte order mark
      {std::string("#\0e c\xff\xff\na: 1\n", 13), false},  // NUL: yaml-cpp reads UTF-16LE (fuzz finding)
      {std::string("a: 1 # \0\nb: 2\n", 14), false},
      {"a: [" + std::string(40, '[') + std::string(41, ']') + "\n", false},  // deeper than the scanner goes
      {"a: {x: 1, x: 2}\na: 3\n", true},    // duplicate keys: kept, for the reader to report
  };
  for (const auto& [text, taken] : cases) EXPECT_EQ(fastAndSame(text), taken) << text;
}

TEST(YamlTree, SameTreesOverExamplesAndFuzzCorpus) {
  int taken = 0;
  for (const char* dir : {"examples", "fuzz/corpus", "fuzz/findings"}) {
    if (!std::filesystem::is_directory(kSource + "/" + dir)) continue;
    for (const auto& e : std::filesystem::recursive_directory_iterator(kSource + "/" + dir))
      if (e.is_regular_file()) {
        const std::string text = fileText(e.path());
        try {
          taken += fastAndSame(text);
        } catch (const std::exception&) {
          // yaml-cpp rejects what the fast scanner took: never
          ADD_FAILURE() << e.path() << ": taken by the fast scanner, a syntax error for yaml-cpp";
        }
      }
  }
  EXPECT_GT(taken, 10);
}

TEST(YamlTree, MarksAreYamlCppsAndListItemsExpandOneAtATime) {
  const std::string text = "# c\nname: x\nbodies:\n  - {name: a, m: [1, 2]}\n  - {name: b}\n";
  Tree t;
  ASSERT_TRUE(io::yaml::fastTree(text, t));
  const Node root = t.root();
  ASSERT_TRUE(root.IsMap());
  EXPECT_EQ(root.mark().line, 1);  // its first key
  EXPECT_EQ(root.size(), 2u);
  const Node bodies = root["bodies"];
  ASSERT_TRUE(bodies.IsSequence());
  EXPECT_EQ(bodies.size(), 2u);
  EXPECT_EQ(bodies.mark().line, 3);
  EXPECT_EQ(bodies.mark().column, 2);  // the first '-'
  const Node a = bodies[0];
  ASSERT_TRUE(a.IsMap());
  EXPECT_EQ(a.mark().column, 4);
  const Node m = a["m"];
  EXPECT_EQ(m[1].Scalar(), "2");
  EXPECT_EQ(m[1].mark().line, 3);
  EXPECT_EQ(m[1].mark().column, 21);
  EXPECT_EQ(m[1].mark().pos, static_cast<int>(text.find("2]")));
  EXPECT_EQ(m[1].Tag(), "?");
  EXPECT_FALSE(a["nothing"]);
  // the next item replaces the expanded one: a node of the first is stale, and says so
  const Node b = bodies[1];
  EXPECT_EQ(b["name"].Scalar(), "b");
  EXPECT_THROW((void)m.size(), std::logic_error);
  EXPECT_EQ(bodies[0]["name"].Scalar(), "a");  // read again
}

TEST(YamlTree, YamlCppTreeKeepsAliasesAndTags) {
  Tree t;
  io::yaml::buildTree("a: &x [1, 2]\nb: *x\nc: \"q\"\nd: !!str 3\ne: ~\n", t);
  const Node root = t.root();
  EXPECT_EQ(root["b"].size(), 2u);
  EXPECT_EQ(root["b"].mark().line, 0);  // the anchored node itself, as yaml-cpp shares it
  EXPECT_EQ(root["c"].Tag(), "!");
  EXPECT_EQ(root["d"].Tag(), "tag:yaml.org,2002:str");
  EXPECT_TRUE(root["e"].IsNull());
}

TEST(YamlTree, LargeGeneratedModelReadsBackEqual) {
  const Model m = io::makeChain(100000);
  const std::string text = io::writeModelYaml(m);
  Tree t;
  EXPECT_TRUE(io::yaml::fastTree(text, t));
  EXPECT_LT(t.numNodes(), 3u * 100000u);  // the items stay unread: about two nodes a link
  const Model back = io::readModelString(text, "big.yaml");
  ASSERT_EQ(back.bodies.size(), m.bodies.size());
  ASSERT_EQ(back.joints.size(), m.joints.size());
  for (std::size_t i = 0; i < m.bodies.size(); i += 997) {
    EXPECT_EQ(back.bodies[i].name, m.bodies[i].name);
    EXPECT_EQ(back.bodies[i].position.x(), m.bodies[i].position.x());
    EXPECT_EQ(back.bodies[i].mark.line, static_cast<int>(i) + 5);  // the header, name, gravity, bodies:
    EXPECT_EQ(back.joints[i].body_i, m.joints[i].body_i);
    EXPECT_EQ(back.joints[i].point_j.x(), m.joints[i].point_j.x());
  }
  EXPECT_EQ(io::writeModelYaml(back), text);
  // an error far down is reported where it is
  std::string bad = text;
  const std::size_t at = bad.find("body_j: link99999,");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, 18, "body_j: link0,");
  try {
    io::readModelString(bad, "big.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.mark().line, 5 + 100000 + 1 + 99998);
    EXPECT_NE(e.detail().find("unknown body 'link0'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace skymbd
