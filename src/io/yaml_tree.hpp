// The model reader's document tree (issue 13: loading large models). A compact tree of our own in
// place of yaml-cpp's YAML::Node: every node one record in one vector (kind, tag, marks, and a
// scalar's text in one arena or in the source text itself), walked through Node, a small view
// with the part of YAML::Node's interface the reader uses.
//
// Two builders fill it, and they agree node for node and mark for mark (tests/io/yaml_tree_test.cpp
// checks that over the examples, the hostile campaign's files and the fuzzing corpus):
//
// - buildTree (yaml_tree.cpp): yaml-cpp's event parser (YAML::Parser and an EventHandler), for
//   any YAML: the same syntax errors, marks, aliases and anchors as YAML::Load had;
// - fastTree: a scanner for the subset that skymbd writes (writeModelYaml, `skymbd gen`): a
//   block mapping of plain keys at column 0 whose values are plain scalars, flow collections on
//   one line, or block lists of those; plain scalars of letters, digits and _ . + - only; no
//   quotes, anchors, tags, tabs or carriage returns. Anything else, anywhere, and it returns false
//   (nothing is reported: the file goes to yaml-cpp). It is some 50-100 times faster than
//   yaml-cpp's parser, and it keeps the items of the block lists unread (Kind::Lazy: their place
//   in the text, validated) until the reader visits them: one item is expanded at a time, into
//   the tree's scratch tree, so that a model of a million links needs no million-node tree.
//
// A Node into an expanded item stays valid until the next item of the tree is expanded; using it
// after that throws std::logic_error (the reader visits one item of a list at a time).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace skymbd::io::yaml {

/// A place in the text: 0-based line, column (bytes) and offset, as yaml-cpp's YAML::Mark;
/// -1 when there is none.
struct Mark {
  int line = -1;
  int column = -1;
  int pos = -1;
};

enum class Kind : std::uint8_t { Null, Scalar, Sequence, Map, Alias, Lazy };

class Tree;

/// A node of a Tree, or no node (a key that a mapping does not have).
class Node {
 public:
  Node() = default;
  explicit operator bool() const { return tree_ != nullptr; }
  bool operator!() const { return tree_ == nullptr; }
  bool IsNull() const { return kind() == Kind::Null; }
  bool IsScalar() const { return kind() == Kind::Scalar; }
  bool IsSequence() const { return kind() == Kind::Sequence; }
  bool IsMap() const { return kind() == Kind::Map; }
  /// The text of a scalar; empty for any other node.
  std::string_view Scalar() const;
  /// yaml-cpp's tag: "?" for a plain scalar or an untagged collection, "!" for a quoted scalar,
  /// the full tag where one is written (tag:yaml.org,2002:str for !!str), "" for a null.
  std::string_view Tag() const;
  yaml::Mark mark() const;
  /// Entries of a mapping, items of a sequence, 0 for anything else.
  std::size_t size() const;
  /// The value of the first entry whose key is the scalar key; no node when there is none (or
  /// this is not a mapping).
  Node operator[](std::string_view key) const;
  Node operator[](const char* key) const { return (*this)[std::string_view(key)]; }
  /// The item of a sequence; no node past its end.
  Node operator[](std::size_t index) const;
  Node operator[](int index) const { return (*this)[static_cast<std::size_t>(index)]; }

  /// An item of a sequence (the Node itself) or an entry of a mapping (first, second).
  struct Entry;
  class iterator;
  iterator begin() const;
  iterator end() const;

 private:
  friend class Tree;
  Node(const Tree* t, std::uint32_t i);
  struct Ref {
    const Tree* tree;
    std::uint32_t index;
  };
  Ref ref() const;  // through aliases and lazy items, checking that the node is still valid
  Kind kind() const;
  const Tree* tree_ = nullptr;
  std::uint32_t index_ = 0;
  std::uint32_t generation_ = 0;  // of tree_, when it is a scratch tree
};

struct Node::Entry : Node {
  Node first, second;
};

class Node::iterator {
 public:
  Entry operator*() const;
  iterator& operator++();
  bool operator!=(const iterator& o) const { return index_ != o.index_; }
  bool operator==(const iterator& o) const { return index_ == o.index_; }

 private:
  friend class Node;
  iterator(const Tree* t, std::uint32_t i, std::uint32_t gen, bool map) : tree_(t), index_(i), generation_(gen), map_(map) {}
  const Tree* tree_;
  std::uint32_t index_;
  std::uint32_t generation_;
  bool map_;
};

class Tree {
 public:
  Tree();
  ~Tree();
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;
  /// The document's node; no node for an empty document.
  Node root() const { return recs_.empty() ? Node() : Node(this, 0); }
  /// Nodes held (a lazy item counts one, expanded or not).
  std::size_t numNodes() const { return recs_.size(); }

  // the builders' interface
  struct Rec {
    Kind kind;
    std::uint8_t in_source;  // a scalar's text is source_[a, a + b), else arena_[a, a + b)
    std::uint16_t tag;       // index into tags_
    std::uint32_t a;         // scalar: offset; collection: one past its last node; alias: target; lazy: offset
    std::uint32_t b;         // scalar: length; collection: nodes directly inside (a mapping: 2 per entry)
    Mark mark;
  };
  void clear();
  void setSource(std::string_view source) { source_ = source; }
  std::string_view source() const { return source_; }
  std::uint32_t add(Kind kind, std::uint16_t tag, const Mark& m);  // a node, as the child of the open collection
  std::uint32_t addScalar(std::string_view text, std::uint16_t tag, const Mark& m);  // text copied into the arena
  std::uint32_t addSourceScalar(std::uint32_t offset, std::uint32_t length, Kind kind, const Mark& m);
  void open(std::uint32_t node) { open_.push_back(node); }
  void close();
  std::uint16_t tagId(std::string_view tag);
  Rec& rec(std::uint32_t i) { return recs_[i]; }
  static constexpr std::uint16_t kPlainTag = 0, kQuotedTag = 1, kNoTag = 2;
  /// The expander of lazy items (set by fastTree).
  using Expander = void (*)(const Tree& owner, const Rec& lazy, Tree& into);

  /// A lazy item is read into a scratch tree: a node of it is valid until the next item is read
  /// on the same read slot. A thread reads on slot 0 unless it says otherwise: a reader that
  /// reads the items of one list on several threads gives each thread a slot of its own, and the
  /// tree is then safe to read from all of them at once (nothing else in it changes).
  static constexpr int kReadSlots = 8;
  static void setReadSlot(int slot);  // this thread's, 0 <= slot < kReadSlots

 private:
  friend class Node;
  const Rec& at(std::uint32_t i) const { return recs_[i]; }
  Node::Ref expand(std::uint32_t lazy) const;
  [[noreturn]] static void stale();
  std::vector<Rec> recs_;
  std::string arena_;
  std::vector<std::string> tags_;
  std::vector<std::uint32_t> open_;
  std::string_view source_;
  Expander expander_ = nullptr;
  // the expanded lazy item, one per read slot (each on a cache line of its own)
  struct alignas(64) Scratch {
    std::unique_ptr<Tree> tree;
    std::uint32_t expanded = UINT32_MAX;
  };
  mutable Scratch scratch_[kReadSlots];
  mutable std::uint32_t generation_ = 0;
  friend bool fastTree(std::string_view text, Tree& out);
};

/// yaml-cpp's parser: the first document of the text into out (and the text is out's source).
/// Throws yaml-cpp's exceptions (YAML::ParserException, YAML::DeepRecursion) on a syntax error.
void buildTree(const std::string& text, Tree& out);

/// The subset scanner (above). The text must outlive the tree. False, and the tree left empty,
/// when the text is not in the subset.
bool fastTree(std::string_view text, Tree& out);

/// The first difference between two trees ("" when they are the same: kinds, tags, scalars,
/// marks), every lazy item expanded; for the tests.
std::string treeDifference(const Tree& a, const Tree& b);

// ---- the small functions, inline (the reader asks millions of them)

inline Node::Node(const Tree* t, std::uint32_t i) : tree_(t), index_(i), generation_(t->generation_) {}

inline Node::Ref Node::ref() const {
  if (generation_ != tree_->generation_) Tree::stale();
  Ref r{tree_, index_};
  const Tree::Rec* rec = &r.tree->at(r.index);
  if (rec->kind == Kind::Alias) {
    r.index = rec->a;
    rec = &r.tree->at(r.index);
  }
  if (rec->kind == Kind::Lazy) r = r.tree->expand(r.index);
  return r;
}

inline Kind Node::kind() const {
  if (!tree_) return Kind::Null;  // (never asked: the reader checks that a node is there first)
  const Ref r = ref();
  return r.tree->at(r.index).kind;
}

inline std::string_view Node::Scalar() const {
  if (!tree_) return {};
  const Ref r = ref();
  const Tree::Rec& rec = r.tree->at(r.index);
  if (rec.kind != Kind::Scalar) return {};
  return std::string_view((rec.in_source ? r.tree->source_.data() : r.tree->arena_.data()) + rec.a, rec.b);
}

inline Mark Node::mark() const {
  if (!tree_) return {};
  const Ref r = ref();
  return r.tree->at(r.index).mark;
}

inline std::size_t Node::size() const {
  if (!tree_) return 0;
  const Ref r = ref();
  const Tree::Rec& rec = r.tree->at(r.index);
  return rec.kind == Kind::Sequence ? rec.b : rec.kind == Kind::Map ? rec.b / 2 : 0;
}

}  // namespace skymbd::io::yaml
