#include "io/yaml_tree.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <sstream>
#include <stdexcept>

namespace skymbd::io::yaml {

// ---- Tree ------------------------------------------------------------------------------------

Tree::Tree() : tags_{"?", "!", ""} {}
Tree::~Tree() = default;

void Tree::clear() {
  recs_.clear();
  arena_.clear();
  tags_.resize(3);
  open_.clear();
  expander_ = nullptr;
  for (Scratch& sc : scratch_) sc.expanded = UINT32_MAX;
  ++generation_;  // every Node into the old contents is stale
}

std::uint32_t Tree::add(Kind kind, std::uint16_t tag, const Mark& m) {
  if (recs_.size() >= UINT32_MAX - 1) throw std::length_error("YAML tree: too many nodes");
  const auto i = static_cast<std::uint32_t>(recs_.size());
  recs_.push_back({kind, 0, tag, 0, 0, m});
  if (!open_.empty()) ++recs_[open_.back()].b;
  return i;
}

std::uint32_t Tree::addScalar(std::string_view text, std::uint16_t tag, const Mark& m) {
  if (arena_.size() + text.size() >= UINT32_MAX) throw std::length_error("YAML tree: too much text");
  const std::uint32_t i = add(Kind::Scalar, tag, m);
  recs_[i].a = static_cast<std::uint32_t>(arena_.size());
  recs_[i].b = static_cast<std::uint32_t>(text.size());
  arena_.append(text);
  return i;
}

std::uint32_t Tree::addSourceScalar(std::uint32_t offset, std::uint32_t length, Kind kind, const Mark& m) {
  const std::uint32_t i = add(kind, kind == Kind::Null ? kNoTag : kPlainTag, m);
  recs_[i].in_source = 1;
  recs_[i].a = offset;
  recs_[i].b = length;
  return i;
}

void Tree::close() {
  recs_[open_.back()].a = static_cast<std::uint32_t>(recs_.size());
  open_.pop_back();
}

std::uint16_t Tree::tagId(std::string_view tag) {
  for (std::size_t k = 0; k < tags_.size(); ++k)
    if (tags_[k] == tag) return static_cast<std::uint16_t>(k);
  if (tags_.size() >= UINT16_MAX) throw std::length_error("YAML tree: too many tags");
  tags_.emplace_back(tag);
  return static_cast<std::uint16_t>(tags_.size() - 1);
}

namespace {
thread_local int t_read_slot = 0;
}  // namespace

void Tree::setReadSlot(int slot) {
  if (slot < 0 || slot >= kReadSlots) throw std::logic_error("YAML tree: no such read slot");
  t_read_slot = slot;
}

Node::Ref Tree::expand(std::uint32_t lazy) const {
  Scratch& sc = scratch_[t_read_slot];
  if (!sc.tree) sc.tree = std::make_unique<Tree>();
  if (sc.expanded != lazy) {
    sc.tree->clear();
    sc.tree->source_ = source_;
    expander_(*this, recs_[lazy], *sc.tree);
    sc.expanded = lazy;
  }
  return {sc.tree.get(), 0};
}

// ---- Node ------------------------------------------------------------------------------------

namespace {
// the node after i and everything inside it
std::uint32_t nextSibling(const Tree::Rec& r, std::uint32_t i) {
  return r.kind == Kind::Map || r.kind == Kind::Sequence ? r.a : i + 1;
}
}  // namespace

void Tree::stale() { throw std::logic_error("YAML tree: a node of a list item used after the next item was read"); }

std::string_view Node::Tag() const {
  if (!tree_) return {};
  const Ref r = ref();
  return r.tree->tags_[r.tree->at(r.index).tag];
}

Node Node::operator[](std::string_view key) const {
  if (!tree_) return {};
  const Ref r = ref();
  const Tree::Rec& rec = r.tree->at(r.index);
  if (rec.kind != Kind::Map) return {};
  const Tree& t = *r.tree;
  for (std::uint32_t k = r.index + 1; k < rec.a;) {
    const std::uint32_t v = nextSibling(t.at(k), k);
    const Tree::Rec& kr = t.at(t.at(k).kind == Kind::Alias ? t.at(k).a : k);  // (keys are never lazy)
    if (kr.kind == Kind::Scalar && kr.b == key.size() &&
        std::string_view((kr.in_source ? t.source_.data() : t.arena_.data()) + kr.a, kr.b) == key)
      return Node(r.tree, v);
    k = nextSibling(t.at(v), v);
  }
  return {};
}

Node Node::operator[](std::size_t index) const {
  if (!tree_) return {};
  const Ref r = ref();
  const Tree::Rec& rec = r.tree->at(r.index);
  if (rec.kind != Kind::Sequence || index >= rec.b) return {};
  std::uint32_t k = r.index + 1;
  for (std::size_t n = 0; n < index; ++n) k = nextSibling(r.tree->at(k), k);
  return Node(r.tree, k);
}

Node::iterator Node::begin() const {
  if (!tree_) return iterator(nullptr, 0, 0, false);
  const Ref r = ref();
  const Tree::Rec& rec = r.tree->at(r.index);
  if (rec.kind != Kind::Map && rec.kind != Kind::Sequence) return iterator(nullptr, 0, 0, false);
  return iterator(r.tree, r.index + 1, r.tree->generation_, rec.kind == Kind::Map);
}

Node::iterator Node::end() const {
  if (!tree_) return iterator(nullptr, 0, 0, false);
  const Ref r = ref();
  const Tree::Rec& rec = r.tree->at(r.index);
  if (rec.kind != Kind::Map && rec.kind != Kind::Sequence) return iterator(nullptr, 0, 0, false);
  return iterator(r.tree, rec.a, r.tree->generation_, rec.kind == Kind::Map);
}

Node::Entry Node::iterator::operator*() const {
  if (generation_ != tree_->generation_) Tree::stale();
  Entry e;
  if (map_) {
    e.first = Node(tree_, index_);
    e.second = Node(tree_, nextSibling(tree_->at(index_), index_));
  } else {
    static_cast<Node&>(e) = Node(tree_, index_);
  }
  return e;
}

Node::iterator& Node::iterator::operator++() {
  if (generation_ != tree_->generation_) Tree::stale();
  index_ = nextSibling(tree_->at(index_), index_);
  if (map_) index_ = nextSibling(tree_->at(index_), index_);
  return *this;
}

// ---- yaml-cpp's events -----------------------------------------------------------------------

namespace {

Mark markOf(const YAML::Mark& m) { return {m.line, m.column, m.pos}; }

class Builder final : public YAML::EventHandler {
 public:
  explicit Builder(Tree& t) : t_(t) {}
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t a) override { anchor(a, t_.add(Kind::Null, Tree::kNoTag, markOf(m))); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t a) override {
    // (the parser has checked that the anchor is there)
    const std::uint32_t target = a < anchors_.size() ? anchors_[a] : 0;
    t_.rec(t_.add(Kind::Alias, Tree::kNoTag, markOf(m))).a = target;
  }
  void OnScalar(const YAML::Mark& m, const std::string& tag, YAML::anchor_t a, const std::string& value) override {
    anchor(a, t_.addScalar(value, t_.tagId(tag), markOf(m)));
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string& tag, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    start(Kind::Sequence, m, tag, a);
  }
  void OnSequenceEnd() override { t_.close(); }
  void OnMapStart(const YAML::Mark& m, const std::string& tag, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    start(Kind::Map, m, tag, a);
  }
  void OnMapEnd() override { t_.close(); }

 private:
  void start(Kind k, const YAML::Mark& m, const std::string& tag, YAML::anchor_t a) {
    const std::uint32_t i = t_.add(k, t_.tagId(tag), markOf(m));
    anchor(a, i);
    t_.open(i);
  }
  void anchor(YAML::anchor_t a, std::uint32_t node) {
    if (a == YAML::NullAnchor) return;
    if (anchors_.size() <= a) anchors_.resize(a + 1, 0);
    anchors_[a] = node;
  }
  Tree& t_;
  std::vector<std::uint32_t> anchors_;
};

}  // namespace

void buildTree(const std::string& text, Tree& out) {
  out.clear();
  out.setSource(text);
  std::istringstream in(text);
  YAML::Parser parser(in);
  Builder builder(out);
  parser.HandleNextDocument(builder);
}

// ---- the subset scanner ----------------------------------------------------------------------

namespace {

constexpr int kMaxFlowDepth = 32;

// the characters of the subset's plain scalars, as a table (the scanner asks it of every byte of
// a model file)
struct PlainChars {
  bool is[256] = {};
  constexpr PlainChars() {
    for (int c = 0; c < 256; ++c)
      is[c] = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
              c == '-' || c == '+';
  }
};
constexpr PlainChars kPlainChars;
bool plainChar(char c) { return kPlainChars.is[static_cast<unsigned char>(c)]; }
bool keyStart(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }

struct Scanner {
  const char* s;
  std::size_t n;
  std::size_t i = 0;
  int line = 0;
  std::size_t line_start = 0;
  Tree* out = nullptr;  // nodes are written when set, else only checked

  char at(std::size_t k) const { return k < n ? s[k] : '\0'; }
  Mark mark() const { return {line, static_cast<int>(i - line_start), static_cast<int>(i)}; }
  void spaces() {
    while (i < n && s[i] == ' ') ++i;
  }
  void newline() {
    ++i;
    ++line;
    line_start = i;
  }

  // a plain scalar ending at one of the terminators (or the end of the text when end_ok)
  bool plain(const char* terminators, bool end_ok) {
    const std::size_t start = i;
    const Mark m = mark();
    std::size_t k = i;  // (a local: the loop keeps it in a register)
    while (k < n && plainChar(s[k])) ++k;
    i = k;
    const std::size_t len = i - start;
    if (len == 0 || (len == 1 && s[start] == '-')) return false;
    if (i == n) {
      if (!end_ok) return false;
    } else {
      const char c = s[i];
      const char* t = terminators;
      while (*t && *t != c) ++t;
      if (!*t) return false;
    }
    if (out) {
      const std::string_view v(s + start, len);
      const bool null = len == 4 && (v == "null" || v == "Null" || v == "NULL");
      out->addSourceScalar(static_cast<std::uint32_t>(start), static_cast<std::uint32_t>(len),
                           null ? Kind::Null : Kind::Scalar, m);
    }
    return true;
  }

  // a flow collection on this line, or a plain scalar inside one
  bool flow(int depth) {
    const char c = at(i);
    if (c != '{' && c != '[') return plain(" ,]}", false);
    if (depth >= kMaxFlowDepth) return false;
    const bool map = c == '{';
    const char close = map ? '}' : ']';
    if (out) out->open(out->add(map ? Kind::Map : Kind::Sequence, Tree::kPlainTag, mark()));
    ++i;
    spaces();
    if (at(i) == close) {
      ++i;
    } else {
      for (;;) {
        if (map) {
          if (!plain(":", false)) return false;
          ++i;
          if (at(i) != ' ') return false;
          spaces();
        }
        if (!flow(depth + 1)) return false;
        spaces();
        if (at(i) == ',') {
          ++i;
          spaces();
          if (at(i) == close) return false;  // a trailing comma
          continue;
        }
        if (at(i) != close) return false;
        ++i;
        break;
      }
    }
    if (out) out->close();
    return true;
  }

  // a value after "key: " or "- ": a flow collection or a plain scalar, alone on its line
  bool value() {
    const char c = at(i);
    if (c == '{' || c == '[') return flow(0);
    return plain(" \n", true);
  }

  // the rest of a line: blanks, a comment after a blank, the line break (or the end of the text)
  bool endOfLine() {
    const std::size_t before = i;
    spaces();
    if (i == n) return true;
    if (s[i] == '#') {
      if (i == before && (i == 0 || s[i - 1] != ' ')) return false;
      while (i < n && s[i] != '\n') {
        if (s[i] == '\r') return false;
        ++i;
      }
      if (i == n) return true;
    }
    if (s[i] != '\n') return false;
    newline();
    return true;
  }

  // past blank and comment lines, to the first content of a line (or the end): its indentation
  bool nextContent(std::size_t& indent) {
    for (;;) {
      spaces();
      if (i == n) return true;
      if (s[i] == '#') {
        while (i < n && s[i] != '\n') {
          if (s[i] == '\r') return false;
          ++i;
        }
        if (i == n) return true;
      }
      if (s[i] != '\n') {
        indent = i - line_start;
        return true;
      }
      newline();
    }
  }

  bool document() {
    std::size_t indent = 0;
    if (!nextContent(indent) || i == n || indent != 0) return false;
    if (out) out->open(out->add(Kind::Map, Tree::kPlainTag, mark()));
    while (i < n) {
      if (indent != 0 || !keyStart(s[i])) return false;
      // the key
      const std::size_t start = i;
      const Mark km = mark();
      while (i < n && (keyStart(s[i]) || (s[i] >= '0' && s[i] <= '9'))) ++i;
      if (at(i) != ':') return false;
      if (out) {
        const std::string_view k(s + start, i - start);
        const bool null = k == "null" || k == "Null" || k == "NULL";
        out->addSourceScalar(static_cast<std::uint32_t>(start), static_cast<std::uint32_t>(i - start),
                             null ? Kind::Null : Kind::Scalar, km);
      }
      ++i;
      const char c = at(i);
      if (c == ' ') spaces();
      else if (c != '\n' && i != n) return false;
      if (i < n && s[i] != '\n' && s[i] != '#') {
        // a value on the key's line
        if (!value() || !endOfLine() || !nextContent(indent)) return false;
        continue;
      }
      // a block list below the key
      if (!endOfLine() || !nextContent(indent)) return false;
      if (i == n || indent == 0) return false;  // (no value: a null, which yaml-cpp marks)
      const std::size_t list_indent = indent;
      if (out) out->open(out->add(Kind::Sequence, Tree::kPlainTag, mark()));
      for (;;) {
        if (at(i) != '-' || at(i + 1) != ' ') return false;
        i += 2;
        spaces();
        const char v = at(i);
        if (v == '{' || v == '[') {
          // checked now, read when the reader gets to it
          if (out) out->rec(out->add(Kind::Lazy, Tree::kPlainTag, mark())).a = static_cast<std::uint32_t>(i);
          Tree* const keep = out;
          out = nullptr;
          const bool ok = flow(0);
          out = keep;
          if (!ok) return false;
        } else if (!value()) {
          return false;
        }
        if (!endOfLine() || !nextContent(indent)) return false;
        if (i == n || indent == 0) break;
        if (indent != list_indent) return false;
      }
      if (out) out->close();
    }
    if (out) out->close();
    return true;
  }
};

void expandItem(const Tree& owner, const Tree::Rec& lazy, Tree& into) {
  const std::string_view text = owner.source();
  Scanner sc{text.data(), text.size()};
  sc.i = lazy.a;
  sc.line = lazy.mark.line;
  sc.line_start = lazy.a - static_cast<std::size_t>(lazy.mark.column);
  sc.out = &into;
  if (!sc.flow(0)) throw std::logic_error("YAML tree: a checked list item does not read back");
}

}  // namespace

bool fastTree(std::string_view text, Tree& out) {
  out.clear();
  // offsets are 32 bits, marks int (the reader takes 512 MiB at most)
  if (text.size() >= (std::size_t{1} << 31)) return false;
  // A NUL byte is yaml-cpp's to judge: among the first four bytes it reads as UTF-16 or UTF-32
  // (yaml-cpp guesses the encoding from them: "#\0..." is UTF-16LE), even inside a comment.
  if (text.find('\0') != std::string_view::npos) return false;
  out.setSource(text);
  Scanner sc{text.data(), text.size()};
  sc.out = &out;
  if (!sc.document()) {
    out.clear();
    return false;
  }
  out.expander_ = expandItem;
  return true;
}

// ---- comparison ------------------------------------------------------------------------------

namespace {

std::string where(const Node& n) {
  const Mark m = n.mark();
  return std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

std::string difference(const Node& a, const Node& b, std::size_t& budget) {
  if (budget-- == 0) return {};
  if (!a != !b) return "one node missing";
  if (!a) return {};
  const Mark ma = a.mark(), mb = b.mark();
  if (ma.line != mb.line || ma.column != mb.column || ma.pos != mb.pos)
    return "marks differ: " + where(a) + " (pos " + std::to_string(ma.pos) + ") and " + where(b) + " (pos " +
           std::to_string(mb.pos) + ")";
  if (a.IsNull() != b.IsNull() || a.IsScalar() != b.IsScalar() || a.IsMap() != b.IsMap() ||
      a.IsSequence() != b.IsSequence())
    return "kinds differ at " + where(a);
  if (a.Tag() != b.Tag()) return "tags differ at " + where(a) + ": '" + std::string(a.Tag()) + "', '" + std::string(b.Tag()) + "'";
  if (a.Scalar() != b.Scalar()) return "scalars differ at " + where(a);
  if (a.size() != b.size()) return "sizes differ at " + where(a);
  auto ia = a.begin(), ib = b.begin();
  for (; ia != a.end() && ib != b.end(); ++ia, ++ib) {
    const Node::Entry ea = *ia, eb = *ib;
    std::string d;
    if (a.IsMap()) {
      d = difference(ea.first, eb.first, budget);
      if (d.empty()) d = difference(ea.second, eb.second, budget);
    } else {
      d = difference(ea, eb, budget);
    }
    if (!d.empty()) return d;
  }
  if ((ia != a.end()) != (ib != b.end())) return "lengths differ at " + where(a);
  return {};
}

}  // namespace

std::string treeDifference(const Tree& a, const Tree& b) {
  std::size_t budget = 20'000'000;  // nodes compared at most (aliases repeat theirs)
  return difference(a.root(), b.root(), budget);
}

}  // namespace skymbd::io::yaml
