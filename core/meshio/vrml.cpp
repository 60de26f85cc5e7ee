#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/fs.h"
#include "core/meshio/detail.h"
#include "core/meshio/mesh_io.h"
#include "core/meshio/scene.h"

namespace station {

using namespace meshio_detail;

namespace {

enum class TokenKind { kEnd, kWord, kString, kOpenBrace, kCloseBrace, kOpenBracket, kCloseBracket };

struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string_view text;
  std::size_t line = 0;
};

// VRML97 lexical rules: '#' comments, commas are whitespace, strings in double quotes with \ escapes.
class Lexer {
 public:
  Lexer(std::string_view data, const std::string& name) : data_(data), name_(name) {}

  // The next token; a kEnd token at the end of the data. Unterminated strings are reported once.
  Result<Token> next() {
    if (peeked_) {
      peeked_ = false;
      return peek_;
    }
    return scan();
  }

  Result<Token> peek() {
    if (!peeked_) {
      STATION_ASSIGN_OR_RETURN(peek_, scan());
      peeked_ = true;
    }
    return peek_;
  }

  std::size_t line() const { return peeked_ ? peek_.line : line_; }

 private:
  static bool isSeparator(char c) { return isSpace(c) || c == ','; }
  static bool isPunct(char c) { return c == '{' || c == '}' || c == '[' || c == ']'; }

  Result<Token> scan() {
    while (pos_ < data_.size()) {
      char c = data_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (isSeparator(c)) {
        ++pos_;
      } else if (c == '#') {
        while (pos_ < data_.size() && data_[pos_] != '\n')
          ++pos_;
      } else {
        break;
      }
    }
    Token token;
    token.line = line_;
    if (pos_ >= data_.size()) return token;
    char c = data_[pos_];
    if (isPunct(c)) {
      token.kind = c == '{'   ? TokenKind::kOpenBrace
                   : c == '}' ? TokenKind::kCloseBrace
                   : c == '[' ? TokenKind::kOpenBracket
                              : TokenKind::kCloseBracket;
      token.text = data_.substr(pos_, 1);
      ++pos_;
      return token;
    }
    if (c == '"') {
      std::size_t start = ++pos_;
      while (pos_ < data_.size() && data_[pos_] != '"') {
        if (data_[pos_] == '\\' && pos_ + 1 < data_.size()) ++pos_;
        if (data_[pos_] == '\n') ++line_;
        ++pos_;
      }
      if (pos_ >= data_.size()) return lineError(name_, token.line, "string is not terminated");
      token.kind = TokenKind::kString;
      token.text = data_.substr(start, pos_ - start);
      ++pos_;
      return token;
    }
    std::size_t start = pos_;
    while (pos_ < data_.size()) {
      char d = data_[pos_];
      if (isSeparator(d) || isPunct(d) || d == '"' || d == '#') break;
      ++pos_;
    }
    token.kind = TokenKind::kWord;
    token.text = data_.substr(start, pos_ - start);
    return token;
  }

  std::string_view data_;
  const std::string& name_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  bool peeked_ = false;
  Token peek_;
};

bool isNumberWord(std::string_view word) {
  if (word.empty()) return false;
  char c = word.front();
  return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
}

std::string clip(std::string_view text) {
  return std::string(text.substr(0, 40));
}

class VrmlParser {
 public:
  VrmlParser(std::string_view data, const std::string& name) : lexer_(data, name), name_(name) {}

  Result<std::vector<SceneNodePtr>> parse() {
    std::vector<SceneNodePtr> roots;
    while (true) {
      STATION_ASSIGN_OR_RETURN(Token token, lexer_.next());
      if (token.kind == TokenKind::kEnd) break;
      if (token.kind != TokenKind::kWord) {
        return lineError(name_, token.line, "expected a node, found '" + clip(token.text) + "'");
      }
      // X3D classic-encoding header statements carry no geometry.
      if (token.text == "PROFILE" || token.text == "COMPONENT") {
        STATION_TRY(expectWord());
        continue;
      }
      if (token.text == "META") {
        STATION_TRY(skipTokens(2));
        continue;
      }
      if (token.text == "UNIT") {
        STATION_TRY(skipTokens(3));
        continue;
      }
      if (token.text == "IMPORT" || token.text == "EXPORT") {
        STATION_TRY(skipTokens(3));
        continue;
      }
      STATION_ASSIGN_OR_RETURN(bool statement, skipStatement(token));
      if (statement) continue;
      STATION_ASSIGN_OR_RETURN(SceneNodePtr node, parseNode(token, 0));
      if (node) roots.push_back(std::move(node));
    }
    return roots;
  }

 private:
  Status expectWord() {
    STATION_ASSIGN_OR_RETURN(Token token, lexer_.next());
    if (token.kind != TokenKind::kWord) return lineError(name_, token.line, "expected a name");
    return ok();
  }

  Status skipTokens(int count) {
    for (int i = 0; i < count; ++i) {
      STATION_ASSIGN_OR_RETURN(Token token, lexer_.next());
      if (token.kind == TokenKind::kEnd) return lineError(name_, token.line, "file ends inside a statement");
    }
    return ok();
  }

  // Skips a balanced [...] or {...} whose opening token was just read, without recursion.
  Status skipBalanced(const Token& open) {
    std::size_t depth = 1;
    while (depth > 0) {
      STATION_ASSIGN_OR_RETURN(Token token, lexer_.next());
      switch (token.kind) {
        case TokenKind::kEnd:
          return lineError(name_, open.line, "'" + std::string(open.text) + "' is never closed");
        case TokenKind::kOpenBrace:
        case TokenKind::kOpenBracket:
          ++depth;
          break;
        case TokenKind::kCloseBrace:
        case TokenKind::kCloseBracket:
          --depth;
          break;
        default:
          break;
      }
    }
    return ok();
  }

  Status expectAndSkip(TokenKind kind, const char* what) {
    STATION_ASSIGN_OR_RETURN(Token token, lexer_.next());
    if (token.kind != kind) return lineError(name_, token.line, std::string("expected ") + what);
    return skipBalanced(token);
  }

  // PROTO / EXTERNPROTO declarations and ROUTEs: skipped; true when `token` started one.
  Result<bool> skipStatement(const Token& token) {
    if (token.kind != TokenKind::kWord) return false;
    if (token.text == "ROUTE") {
      // ROUTE a.b TO c.d
      STATION_TRY(skipTokens(3));
      return true;
    }
    if (token.text == "PROTO") {
      STATION_TRY(expectWord());
      STATION_TRY(expectAndSkip(TokenKind::kOpenBracket, "'[' after PROTO name"));
      STATION_TRY(expectAndSkip(TokenKind::kOpenBrace, "'{' for the PROTO body"));
      return true;
    }
    if (token.text == "EXTERNPROTO") {
      STATION_TRY(expectWord());
      STATION_TRY(expectAndSkip(TokenKind::kOpenBracket, "'[' after EXTERNPROTO name"));
      STATION_ASSIGN_OR_RETURN(Token url, lexer_.next());
      if (url.kind == TokenKind::kOpenBracket) {
        STATION_TRY(skipBalanced(url));
        return true;
      }
      if (url.kind != TokenKind::kString) return lineError(name_, url.line, "expected the EXTERNPROTO URL");
      return true;
    }
    return false;
  }

  // A node statement starting with `first` (DEF name Type {...}, USE name, NULL or Type {...}).
  Result<SceneNodePtr> parseNode(const Token& first, int depth) {
    if (depth > kMaxSceneDepth) {
      return lineError(name_, first.line, "nodes nested deeper than " + std::to_string(kMaxSceneDepth));
    }
    if (first.kind != TokenKind::kWord) {
      return lineError(name_, first.line, "expected a node, found '" + clip(first.text) + "'");
    }
    if (first.text == "NULL") return SceneNodePtr();
    if (first.text == "USE") {
      STATION_ASSIGN_OR_RETURN(Token id, lexer_.next());
      if (id.kind != TokenKind::kWord) return lineError(name_, id.line, "expected a name after USE");
      auto it = defs_.find(std::string(id.text));
      if (it == defs_.end())
        return lineError(name_, id.line, "USE of undefined name '" + clip(id.text) + "'");
      return it->second;
    }
    std::string def;
    Token type = first;
    if (first.text == "DEF") {
      STATION_ASSIGN_OR_RETURN(Token id, lexer_.next());
      if (id.kind != TokenKind::kWord) return lineError(name_, id.line, "expected a name after DEF");
      def = std::string(id.text);
      STATION_ASSIGN_OR_RETURN(type, lexer_.next());
      if (type.kind != TokenKind::kWord)
        return lineError(name_, type.line, "expected a node type after DEF " + clip(def));
    }
    if (isNumberWord(type.text))
      return lineError(name_, type.line, "expected a node type, found '" + clip(type.text) + "'");
    STATION_ASSIGN_OR_RETURN(Token open, lexer_.next());
    if (open.kind != TokenKind::kOpenBrace) {
      return lineError(name_, open.line, "expected '{' after node type '" + clip(type.text) + "'");
    }
    auto node = std::make_shared<SceneNode>();
    node->type = std::string(type.text);
    node->def = def;
    node->line = type.line;
    STATION_TRY(parseBody(*node, depth));
    // Registered only now, so a node cannot USE itself and the graph has no cycles.
    if (!def.empty()) defs_[def] = node;
    return SceneNodePtr(node);
  }

  static bool isInterfaceKeyword(std::string_view word) {
    return word == "field" || word == "exposedField" || word == "eventIn" || word == "eventOut" ||
           word == "initializeOnly" || word == "inputOutput" || word == "inputOnly" || word == "outputOnly";
  }

  Status parseBody(SceneNode& node, int depth) {
    while (true) {
      STATION_ASSIGN_OR_RETURN(Token token, lexer_.next());
      if (token.kind == TokenKind::kCloseBrace) return ok();
      if (token.kind == TokenKind::kEnd)
        return lineError(name_, node.line, node.type + " node is never closed");
      if (token.kind != TokenKind::kWord) {
        return lineError(name_, token.line,
                         "expected a field name in " + node.type + ", found '" + clip(token.text) + "'");
      }
      STATION_ASSIGN_OR_RETURN(bool statement, skipStatement(token));
      if (statement) continue;
      if (isInterfaceKeyword(token.text)) {
        // Script interface: "field SFFloat x 0.5", "eventIn SFTime t".
        bool hasValue = token.text == "field" || token.text == "exposedField" ||
                        token.text == "initializeOnly" || token.text == "inputOutput";
        STATION_TRY(expectWord());
        STATION_ASSIGN_OR_RETURN(Token fieldName, lexer_.next());
        if (fieldName.kind != TokenKind::kWord)
          return lineError(name_, fieldName.line, "expected a field name");
        if (hasValue) {
          SceneField ignored;
          STATION_TRY(parseValue(ignored, node, depth));
        }
        continue;
      }
      if (node.fields.size() >= 1024) return lineError(name_, token.line, "too many fields in " + node.type);
      SceneField field;
      field.name = std::string(token.text);
      STATION_ASSIGN_OR_RETURN(Token peeked, lexer_.peek());
      field.line = peeked.line;
      STATION_TRY(parseValue(field, node, depth));
      node.fields.push_back(std::move(field));
    }
  }

  Status addNumber(SceneField& field, const Token& token) {
    double value = 0;
    if (token.text == "TRUE") {
      value = 1;
    } else if (token.text == "FALSE") {
      value = 0;
    } else if (!parseDouble(token.text, value)) {
      std::int64_t integer = 0;
      if (!parseInt64(token.text, integer, true)) {
        return lineError(name_, token.line, "bad number '" + clip(token.text) + "' in field " + field.name);
      }
      value = static_cast<double>(integer);
    }
    field.numbers.push_back(value);
    return ok();
  }

  // Numbers and booleans; nan / inf are not VRML but are read as numbers so the error says "not finite".
  static bool isValueWord(std::string_view word) {
    if (isNumberWord(word) || word == "TRUE" || word == "FALSE") return true;
    std::string lower;
    for (char c : word.substr(0, 9))
      lower += static_cast<char>(c >= 'A' && c <= 'Z' ? c + 32 : c);
    return word.size() <= 8 && (lower == "nan" || lower == "inf" || lower == "infinity");
  }

  Status parseValue(SceneField& field, const SceneNode& owner, int depth) {
    STATION_ASSIGN_OR_RETURN(Token token, lexer_.next());
    switch (token.kind) {
      case TokenKind::kEnd:
        return lineError(name_, token.line, "file ends before the value of " + owner.type + "." + field.name);
      case TokenKind::kString:
        return ok();
      case TokenKind::kOpenBracket:
        return parseList(field, owner, depth);
      case TokenKind::kWord:
        break;
      default:
        return lineError(name_, token.line,
                         "unexpected '" + clip(token.text) + "' in " + owner.type + "." + field.name);
    }
    if (token.text == "IS") return expectWord();
    if (isValueWord(token.text)) {
      STATION_TRY(addNumber(field, token));
      // An SF value of several numbers (SFVec3f, SFRotation, SFColor, SFImage) continues while numbers
      // follow.
      while (true) {
        STATION_ASSIGN_OR_RETURN(Token more, lexer_.peek());
        if (more.kind != TokenKind::kWord || !isValueWord(more.text)) break;
        STATION_TRY(lexer_.next());
        STATION_TRY(addNumber(field, more));
      }
      return ok();
    }
    STATION_ASSIGN_OR_RETURN(SceneNodePtr node, parseNode(token, depth + 1));
    field.nodes.push_back(std::move(node));
    return ok();
  }

  Status parseList(SceneField& field, const SceneNode& owner, int depth) {
    while (true) {
      STATION_ASSIGN_OR_RETURN(Token token, lexer_.next());
      switch (token.kind) {
        case TokenKind::kCloseBracket:
          return ok();
        case TokenKind::kEnd:
          return lineError(name_, field.line,
                           "list of " + owner.type + "." + field.name + " is never closed");
        case TokenKind::kString:
          continue;
        case TokenKind::kWord:
          break;
        default:
          return lineError(name_, token.line,
                           "unexpected '" + clip(token.text) + "' in " + owner.type + "." + field.name);
      }
      if (isValueWord(token.text)) {
        STATION_TRY(addNumber(field, token));
        continue;
      }
      STATION_ASSIGN_OR_RETURN(bool statement, skipStatement(token));
      if (statement) continue;
      if (!field.numbers.empty()) {
        // Inside a list of numbers a stray word is a bad number, not the start of a node.
        return lineError(name_, token.line,
                         "bad number '" + clip(token.text) + "' in " + owner.type + "." + field.name);
      }
      STATION_ASSIGN_OR_RETURN(SceneNodePtr node, parseNode(token, depth + 1));
      if (node) field.nodes.push_back(std::move(node));
    }
  }

  Lexer lexer_;
  const std::string& name_;
  std::unordered_map<std::string, SceneNodePtr> defs_;
};

Result<Mesh> readVrmlText(std::string_view data, const std::string& name, const MeshReadLimits& limits) {
  if (data.substr(0, 3) == "\xEF\xBB\xBF") data.remove_prefix(3);
  if (data.substr(0, 10) == "#VRML V1.0")
    return lineError(name, 1, "VRML 1.0 is not supported (only VRML97 / V2.0)");
  if (data.substr(0, 10) != "#VRML V2.0" && data.substr(0, 5) != "#X3D ") {
    return lineError(name, 1, "not a VRML97 file (expected '#VRML V2.0 utf8' on the first line)");
  }
  VrmlParser parser(data, name);
  STATION_ASSIGN_OR_RETURN(std::vector<SceneNodePtr> roots, parser.parse());
  return sceneToMesh(roots, name, limits);
}

}  // namespace

Result<Mesh> readVrml(std::string_view data, const std::string& name, const MeshReadLimits& limits) {
  return guardedRead(name, [&]() -> Result<Mesh> {
    if (looksGzipped(data)) {
      STATION_ASSIGN_OR_RETURN(std::string inflated, gunzip(data, name, kMaxInflatedBytes));
      return readVrmlText(inflated, name, limits);
    }
    return readVrmlText(data, name, limits);
  });
}

}  // namespace station
