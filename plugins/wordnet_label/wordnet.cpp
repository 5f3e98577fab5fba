#include "wordnet.hpp"

#include <algorithm>
#include <deque>
#include <sstream>
#include <string_view>

#include "qnav/error.hpp"

namespace qnav::wordnet {

namespace {

const char* const kPackageHint = "install the Debian package wordnet-base (apt-get install wordnet-base)";

std::ifstream open_file(const std::filesystem::path& dir, const char* name) {
  if (!std::filesystem::is_directory(dir))
    throw Error("WordNet database folder \"" + dir.string() + "\" does not exist; " + kPackageHint +
                " or set wordnet_dir to the folder holding index.noun and data.noun");
  const std::filesystem::path file = dir / name;
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw Error("WordNet database folder \"" + dir.string() + "\" has no readable " + name + "; " + kPackageHint +
                " or set wordnet_dir to the folder holding index.noun and data.noun");
  return in;
}

[[noreturn]] void corrupt(const std::filesystem::path& file, const std::string& where, const std::string& what) {
  throw Error(file.string() + ":" + where + ": " + what + " (is this a WordNet 3.0 database?)");
}

}  // namespace

NounDatabase::NounDatabase(const std::filesystem::path& dir) : dir_(dir) {
  // index.noun: lemma pos synset_cnt p_cnt [ptr_symbol]... sense_cnt tagsense_cnt offset...
  // The offsets are the last synset_cnt fields, in WordNet's sense order.
  std::ifstream index = open_file(dir_, "index.noun");
  // Split by hand: istringstream per line made this load three times slower.
  std::string line;
  std::vector<std::string_view> tok;
  for (int line_no = 1; std::getline(index, line); ++line_no) {
    if (line.empty() || line[0] == ' ') continue;  // the licence header is indented
    tok.clear();
    const std::string_view text(line);
    for (size_t i = 0; i < text.size();) {
      const size_t end = std::min(text.find(' ', i), text.size());
      if (end > i) tok.push_back(text.substr(i, end - i));
      i = end + 1;
    }
    if (tok.size() < 6) corrupt(dir_ / "index.noun", std::to_string(line_no), "too few fields");
    const long count = std::strtol(std::string(tok[2]).c_str(), nullptr, 10);
    if (count <= 0 || static_cast<size_t>(count) + 4 > tok.size())
      corrupt(dir_ / "index.noun", std::to_string(line_no), "bad synset count \"" + std::string(tok[2]) + "\"");
    std::vector<SynsetId>& offsets = index_[std::string(tok[0])];
    for (size_t i = tok.size() - static_cast<size_t>(count); i < tok.size(); ++i)
      offsets.push_back(static_cast<SynsetId>(std::strtoul(std::string(tok[i]).c_str(), nullptr, 10)));
  }
  if (index_.empty()) corrupt(dir_ / "index.noun", "1", "no lemma found");

  // noun.exc: inflected form, then one or more base forms.
  std::ifstream exc = open_file(dir_, "noun.exc");
  while (std::getline(exc, line)) {
    std::istringstream fields(line);
    std::string form, base;
    if (!(fields >> form)) continue;
    while (fields >> base) exceptions_[form].push_back(base);
  }

  data_ = open_file(dir_, "data.noun");
}

const std::vector<SynsetId>& NounDatabase::senses(const std::string& lemma) const {
  static const std::vector<SynsetId> kNone;
  const auto it = index_.find(lemma);
  return it == index_.end() ? kNone : it->second;
}

std::vector<SynsetId> NounDatabase::lookup(const std::string& word) const {
  if (const auto& s = senses(word); !s.empty()) return s;
  std::vector<SynsetId> out;
  auto add = [&](const std::string& base) {
    for (SynsetId id : senses(base))
      if (std::find(out.begin(), out.end(), id) == out.end()) out.push_back(id);
  };
  if (const auto it = exceptions_.find(word); it != exceptions_.end())
    for (const auto& base : it->second) add(base);
  if (!out.empty()) return out;
  // WordNet's noun detachment rules (morph.c), in its order.
  static const std::pair<const char*, const char*> kRules[] = {{"s", ""},      {"ses", "s"},   {"xes", "x"},
                                                               {"zes", "z"},   {"ches", "ch"}, {"shes", "sh"},
                                                               {"men", "man"}, {"ies", "y"}};
  for (const auto& [suffix, replacement] : kRules) {
    const std::string suf = suffix;
    if (word.size() > suf.size() && word.compare(word.size() - suf.size(), suf.size(), suf) == 0)
      add(word.substr(0, word.size() - suf.size()) + replacement);
  }
  return out;
}

const NounDatabase::Synset& NounDatabase::synset(SynsetId id) {
  if (const auto it = synsets_.find(id); it != synsets_.end()) return it->second;
  // data.noun: offset lex_filenum ss_type w_cnt(hex) [word lex_id]... p_cnt [sym offset pos st]... | gloss
  // The offset is the line's byte position, so one seek finds it.
  const std::filesystem::path file = dir_ / "data.noun";
  const std::string where = "offset " + std::to_string(id);
  data_.clear();
  data_.seekg(static_cast<std::streamoff>(id));
  std::string line;
  if (!std::getline(data_, line)) corrupt(file, where, "no synset at this offset");
  std::istringstream fields(line.substr(0, line.find(" | ")));
  std::string offset, lex_file, type, hex_count;
  fields >> offset >> lex_file >> type >> hex_count;
  if (!fields || std::strtoul(offset.c_str(), nullptr, 10) != id)
    corrupt(file, where, "the line there does not start with its own offset");
  Synset s;
  const unsigned long word_count = std::strtoul(hex_count.c_str(), nullptr, 16);
  for (unsigned long i = 0; i < word_count; ++i) {
    std::string word, lex_id;
    if (!(fields >> word >> lex_id)) corrupt(file, where, "fewer words than its count");
    // Adjective markers such as "(p)" never occur on nouns; the word is kept as written.
    s.words.push_back(word);
  }
  int pointer_count = 0;
  if (!(fields >> pointer_count)) corrupt(file, where, "no pointer count");
  for (int i = 0; i < pointer_count; ++i) {
    std::string symbol, target, pos, source_target;
    if (!(fields >> symbol >> target >> pos >> source_target)) corrupt(file, where, "fewer pointers than its count");
    if ((symbol == "@" || symbol == "@i") && pos == "n")
      s.hypernyms.push_back(static_cast<SynsetId>(std::strtoul(target.c_str(), nullptr, 10)));
  }
  return synsets_.emplace(id, std::move(s)).first->second;
}

const std::vector<SynsetId>& NounDatabase::hypernyms(SynsetId id) { return synset(id).hypernyms; }

std::vector<std::string> NounDatabase::words(SynsetId id) { return synset(id).words; }

const std::vector<std::pair<SynsetId, int>>& NounDatabase::ancestors(SynsetId id) {
  if (const auto it = ancestors_.find(id); it != ancestors_.end()) return it->second;
  // Breadth-first upwards, so the first visit of a synset is at its fewest hops.
  std::unordered_map<SynsetId, int> hops{{id, 0}};
  std::deque<SynsetId> queue{id};
  while (!queue.empty()) {
    const SynsetId s = queue.front();
    queue.pop_front();
    for (SynsetId h : hypernyms(s)) {
      if (hops.count(h)) continue;
      hops.emplace(h, hops[s] + 1);
      queue.push_back(h);
    }
  }
  std::vector<std::pair<SynsetId, int>> sorted(hops.begin(), hops.end());
  std::sort(sorted.begin(), sorted.end());
  return ancestors_.emplace(id, std::move(sorted)).first->second;
}

int NounDatabase::depth(SynsetId id) {
  if (const auto it = depth_.find(id); it != depth_.end()) return it->second;
  // The noun hierarchy is a DAG of depth below 20, so the recursion stays shallow.
  int d = 1;
  const auto& ups = hypernyms(id);
  if (!ups.empty()) {
    d = depth(ups.front()) + 1;
    for (SynsetId h : ups) d = std::min(d, depth(h) + 1);
  }
  depth_.emplace(id, d);
  return d;
}

namespace {
// Calls f(subsumer, steps from a, steps from b) for every common hypernym of a and b. Both
// ancestor lists are sorted by id: one merge pass finds them.
template <class F>
void for_each_common_subsumer(const std::vector<std::pair<SynsetId, int>>& aa,
                              const std::vector<std::pair<SynsetId, int>>& bb, F&& f) {
  for (size_t i = 0, j = 0; i < aa.size() && j < bb.size();) {
    if (aa[i].first < bb[j].first) {
      ++i;
    } else if (bb[j].first < aa[i].first) {
      ++j;
    } else {
      f(aa[i].first, aa[i].second, bb[j].second);
      ++i;
      ++j;
    }
  }
}
}  // namespace

double NounDatabase::wup(SynsetId a, SynsetId b) {
  if (a == b) return 1.0;
  double best = 0.0;
  for_each_common_subsumer(ancestors(a), ancestors(b), [&](SynsetId s, int da, int db) {
    const double d = depth(s);
    best = std::max(best, 2.0 * d / (da + db + 2.0 * d));
  });
  return best;
}

double NounDatabase::path(SynsetId a, SynsetId b) {
  if (a == b) return 1.0;
  int shortest = -1;
  for_each_common_subsumer(ancestors(a), ancestors(b), [&](SynsetId, int da, int db) {
    if (shortest < 0 || da + db < shortest) shortest = da + db;
  });
  return shortest < 0 ? 0.0 : 1.0 / (1.0 + shortest);
}

bool NounDatabase::is_a(SynsetId id, SynsetId ancestor) {
  const auto& all = ancestors(id);
  return std::binary_search(all.begin(), all.end(), std::make_pair(ancestor, 0),
                            [](const auto& x, const auto& y) { return x.first < y.first; });
}

}  // namespace qnav::wordnet
