#pragma once
// The noun half of a WordNet 3.0 database, read from its own text files (the layout of
// wndb(5WN): index.noun, data.noun, noun.exc), and two similarities over the hypernym DAG.
// No WordNet C library is used: its API keeps the open files and search results in global
// state, which two plugin instances in one process would share.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace qnav::wordnet {

// A noun synset, named by its byte offset in data.noun (WordNet's own synset key).
using SynsetId = std::uint32_t;

class NounDatabase {
 public:
  // Reads index.noun and noun.exc from `dir` at once; data.noun is read on demand, one
  // synset line per first use. Throws qnav::Error naming the folder and the Debian package
  // when a file is missing, and naming the file and line when one cannot be parsed.
  explicit NounDatabase(const std::filesystem::path& dir);

  const std::filesystem::path& folder() const { return dir_; }

  // The noun senses of a lemma in WordNet's spelling (lower case, '_' between words), most
  // frequent first; empty if the lemma is not in the index.
  const std::vector<SynsetId>& senses(const std::string& lemma) const;

  // The senses of `word` after WordNet's noun morphology ("morphy"): the word itself, then
  // its base forms from noun.exc ("mice" -> "mouse"), then the inflection rules ("shelves"
  // is in noun.exc; "chairs" -> "chair", "boxes" -> "box", "batteries" -> "battery").
  std::vector<SynsetId> lookup(const std::string& word) const;

  // The hypernyms of a synset: '@' (class) and '@i' (instance) pointers.
  const std::vector<SynsetId>& hypernyms(SynsetId id);

  // Every synset reachable upwards from `id` (itself included, at 0 hops) with the fewest
  // hops to it, sorted by id.
  const std::vector<std::pair<SynsetId, int>>& ancestors(SynsetId id);

  // 1 + the fewest hypernym hops from `id` to a synset with no hypernym (entity.n.01 = 1).
  int depth(SynsetId id);

  // Wu & Palmer (1994): max over common subsumers c of 2 d(c) / (h_a + h_b + 2 d(c)), with
  // d(c) = depth(c) and h_x the hops from x up to c. 1 for the same synset, in (0, 1].
  double wup(SynsetId a, SynsetId b);
  // 1 / (1 + the shortest path between a and b through a common subsumer), 0 if none.
  double path(SynsetId a, SynsetId b);

  // True when `ancestor` is `id` or one of its hypernyms, transitively.
  bool is_a(SynsetId id, SynsetId ancestor);

  // The words of a synset as data.noun lists them ("sofa", "couch", "lounge").
  std::vector<std::string> words(SynsetId id);

 private:
  struct Synset {
    std::vector<std::string> words;
    std::vector<SynsetId> hypernyms;
  };
  const Synset& synset(SynsetId id);

  std::filesystem::path dir_;
  std::unordered_map<std::string, std::vector<SynsetId>> index_;
  std::unordered_map<std::string, std::vector<std::string>> exceptions_;
  std::ifstream data_;
  std::unordered_map<SynsetId, Synset> synsets_;
  std::unordered_map<SynsetId, std::vector<std::pair<SynsetId, int>>> ancestors_;
  std::unordered_map<SynsetId, int> depth_;
};

}  // namespace qnav::wordnet
