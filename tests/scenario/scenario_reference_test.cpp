// docs/scenario-reference.md against the loader, both ways: every key the reference lists is
// accepted (the reference's examples load, and together they give every listed key), and every
// key the loader reads, in the examples and in the shipped scenarios, is listed.

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "armctl/model/serial_chain.hpp"
#include "armctl/scenario/scenario.hpp"
#include "support/test_support.hpp"

namespace armctl::scenario {
namespace {

struct Reference {
  std::set<std::string> keys;  ///< "controller.kp", from the tables' rows
  /// The keys the checks of "listed => given by an example" skip: a table's rows repeated for
  /// a second path ("<!-- keys: plant, simulation.arm -->") and the PARAM rows of
  /// [uncertainty], one per [plant] key: the examples give a few of each, not all.
  std::set<std::string> repeated;
  std::vector<std::string> examples;  ///< the ```toml blocks
};

std::vector<std::string> Paths(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string path;
  while (std::getline(in, path, ',')) {
    path.erase(0, path.find_first_not_of(' '));
    path.erase(path.find_last_not_of(' ') + 1);
    out.push_back(path);
  }
  if (out.empty()) out.emplace_back();  // "<!-- keys: -->": the top level
  return out;
}

// The keys: rows "| `key` | ..." of a table after a line "<!-- keys: PATH, ... -->" (PATH empty
// for the top level; a key PARAM.x stands for each [plant] key's); the examples: every ```toml
// block.
Reference ReadReference() {
  std::istringstream in(testing::ReadText(testing::SourceDir() + "/docs/scenario-reference.md"));
  Reference r;
  std::string line, block;
  std::vector<std::string> paths;
  std::vector<std::string> param_rows;  // "uncertainty.PARAM.min", expanded at the end
  bool in_table = false, in_block = false;
  while (std::getline(in, line)) {
    if (in_block) {
      if (line == "```") {
        r.examples.push_back(block);
        in_block = false;
      } else {
        block += line + "\n";
      }
      continue;
    }
    if (line == "```toml") {
      in_block = true;
      block.clear();
      continue;
    }
    if (line.rfind("<!-- keys:", 0) == 0) {
      const size_t a = line.find(':') + 1, b = line.find("-->");
      paths = Paths(line.substr(a, b - a));
      in_table = true;
      continue;
    }
    if (in_table && line.rfind("| `", 0) == 0) {
      const size_t end = line.find('`', 3);
      const std::string key = line.substr(3, end - 3);
      for (size_t i = 0; i < paths.size(); ++i) {
        const std::string dotted = paths[i].empty() ? key : paths[i] + "." + key;
        if (key.rfind("PARAM", 0) == 0) {
          param_rows.push_back(dotted);
          continue;
        }
        // A [robot]'s linkK and jointK rows stand for every link and joint an arm may have.
        const bool link = key.rfind("linkK", 0) == 0, joint = key.rfind("jointK", 0) == 0;
        if (link || joint) {
          const size_t k = dotted.size() - key.size() + (link ? 4 : 5);
          for (int index = 1; index <= model::kMaxChainJoints; ++index) {
            std::string numbered = dotted;
            numbered.replace(k, 1, std::to_string(index));
            r.keys.insert(numbered);
            r.repeated.insert(numbered);
          }
          continue;
        }
        r.keys.insert(dotted);
        if (i > 0) r.repeated.insert(dotted);
      }
    } else if (in_table && line.empty()) {
      in_table = false;
    }
  }
  for (const std::string& row : param_rows) {
    const size_t at = row.find("PARAM");
    for (const std::string& key : r.keys) {
      if (key.rfind("plant.", 0) != 0) continue;
      std::string dotted = row;
      dotted.replace(at, 5, key.substr(6));
      r.keys.insert(dotted);
      r.repeated.insert(dotted);
    }
  }
  return r;
}

void Merge(const std::map<std::string, bool>& from, std::map<std::string, bool>* into) {
  for (const auto& [key, present] : from) (*into)[key] = (*into)[key] || present;
}

TEST(ScenarioReferenceTest, ListsExactlyTheKeysTheLoaderReads) {
  const Reference ref = ReadReference();
  ASSERT_GT(ref.keys.size(), 50u) << "the reference's tables were not found";
  ASSERT_FALSE(ref.examples.empty());
  std::map<std::string, bool> read;
  for (size_t i = 0; i < ref.examples.size(); ++i) {
    try {
      Merge(KeysRead(ref.examples[i],
                     testing::SourceDir() + "/docs/example " + std::to_string(i + 1)),
            &read);
    } catch (const ScenarioError& e) {
      ADD_FAILURE() << "the reference's example " << i + 1 << " does not load: " << e.what();
    }
  }
  for (const std::string& key : ref.keys) {
    if (ref.repeated.count(key)) continue;
    const auto it = read.find(key);
    EXPECT_TRUE(it != read.end()) << key << ": listed, but the loader never reads it";
    if (it != read.end()) {
      EXPECT_TRUE(it->second) << key << ": listed, but no example gives it";
    }
  }
  for (const auto& [key, present] : read) {
    EXPECT_TRUE(ref.keys.count(key)) << key << ": read by the loader, missing from the reference";
  }
}

TEST(ScenarioReferenceTest, ShippedScenariosUseOnlyListedKeys) {
  const Reference ref = ReadReference();
  for (const auto& entry :
       std::filesystem::directory_iterator(testing::SourceDir() + "/scenarios")) {
    if (entry.path().extension() != ".toml") continue;
    const std::string text = testing::ReadText(entry.path().string());
    for (const auto& [key, present] : KeysRead(text, entry.path().string())) {
      EXPECT_TRUE(ref.keys.count(key))
          << entry.path().filename() << ": " << key << " is read but not in the reference";
    }
  }
}

}  // namespace
}  // namespace armctl::scenario
