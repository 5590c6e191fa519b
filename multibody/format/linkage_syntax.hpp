// The linkage format's syntax, inside the reader: expression trees and a
// cursor over one statement's tokens (linkage_parser.cpp reads the file).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/format/linkage_lexer.hpp"

namespace mechsynth::multibody::linkage_detail {

constexpr int kMaxDepth = 200;  // expression nesting: bounded recursion on any input

// Expression syntax tree

struct Ast {
  enum Kind { Number, Name, Neg, Binary, Call, Pair, Member } kind = Number;
  char op = 0;         // Binary: + - * / ; Member: x or y
  double number = 0.0;
  std::string name;    // Name, Call
  std::vector<std::unique_ptr<Ast>> args;
  SourceLocation at;
  Ast() = default;
  Ast(const Ast&) = delete;
  Ast& operator=(const Ast&) = delete;
  // Iterative: `1 + 1 + ... + 1` with 300,000 terms is a chain that deep,
  // and the default destructor's recursion overflowed the stack.
  ~Ast() {
    std::vector<std::unique_ptr<Ast>> owned;
    for (auto& c : args)
      if (c) owned.push_back(std::move(c));
    while (!owned.empty()) {
      std::unique_ptr<Ast> n = std::move(owned.back());
      owned.pop_back();
      for (auto& c : n->args)
        if (c) owned.push_back(std::move(c));
    }
  }
};
using AstPtr = std::unique_ptr<Ast>;

struct Statement {
  std::vector<Token> tokens;  // without the end of line
  SourceLocation at() const { return tokens.front().at; }
};

// A cursor over one statement's tokens.
class Cursor {
 public:
  Cursor(const Statement& s, const std::string& file) : t_(s.tokens), file_(file) {}
  bool done() const { return k_ >= t_.size(); }
  const Token& peek() const { return k_ < t_.size() ? t_[k_] : endToken(); }
  const Token& next() {
    const Token& tok = peek();
    if (k_ < t_.size()) ++k_;
    return tok;
  }
  [[noreturn]] void fail(const Token& at, const std::string& msg) const { throw LinkageError(file_, at.at, msg); }
  [[noreturn]] void fail(SourceLocation at, const std::string& msg) const { throw LinkageError(file_, at, msg); }
  const Token& expectName(const char* what) {
    const Token& tok = next();
    if (tok.kind != Token::Kind::Name) fail(tok, std::string("expected ") + what + describe(tok));
    return tok;
  }
  void expectPunct(const char* p) {
    const Token& tok = next();
    if (!tok.is(p)) fail(tok, std::string("expected '") + p + "'" + describe(tok));
  }
  void expectKeyword(const char* k) {
    const Token& tok = next();
    if (!tok.isName(k)) fail(tok, std::string("expected '") + k + "'" + describe(tok));
  }
  bool accept(const char* p) {
    if (peek().is(p)) return ++k_, true;
    return false;
  }
  void expectEnd() {
    if (!done()) fail(peek(), "unexpected '" + peek().text + "' at the end of the statement");
  }
  static std::string describe(const Token& t) {
    switch (t.kind) {
      case Token::Kind::EndOfLine:
      case Token::Kind::EndOfFile: return ", found the end of the line";
      case Token::Kind::Number: return ", found the number " + t.text;
      default: return ", found '" + t.text + "'";
    }
  }

  AstPtr expression() { return sum(0); }

 private:
  const Token& endToken() const {
    static thread_local Token end;
    end = {Token::Kind::EndOfLine, "", 0.0, t_.empty() ? SourceLocation{} : t_.back().at, t_.empty() ? 0 : t_.back().offset};
    if (!t_.empty()) end.at.col += static_cast<int>(t_.back().text.size());
    return end;
  }
  void depth(int d, const Token& at) const {
    if (d > kMaxDepth) fail(at, "expression nested too deeply");
  }
  // Left-associative binary levels: sum of products of unaries.
  AstPtr sum(int d) { return binaryLevel(d, "+", "-", &Cursor::product); }
  AstPtr product(int d) { return binaryLevel(d, "*", "/", &Cursor::unary); }
  AstPtr binaryLevel(int d, const char* op1, const char* op2, AstPtr (Cursor::*operand)(int)) {
    depth(d, peek());
    AstPtr left = (this->*operand)(d + 1);
    while (peek().is(op1) || peek().is(op2)) {
      const Token& op = next();
      auto n = std::make_unique<Ast>();
      n->kind = Ast::Binary;
      n->op = op.text[0];
      n->at = op.at;
      n->args.push_back(std::move(left));
      n->args.push_back((this->*operand)(d + 1));
      left = std::move(n);
    }
    return left;
  }
  AstPtr unary(int d) {
    depth(d, peek());
    if (peek().is("-")) {
      const Token& op = next();
      auto n = std::make_unique<Ast>();
      n->kind = Ast::Neg;
      n->at = op.at;
      n->args.push_back(unary(d + 1));
      return n;
    }
    if (peek().is("+")) {
      next();
      return unary(d + 1);
    }
    AstPtr p = primary(d + 1);
    while (peek().is(".")) {
      next();
      const Token& m = next();
      if (!(m.isName("x") || m.isName("y"))) fail(m, "after '.', expected x or y" + describe(m));
      auto n = std::make_unique<Ast>();
      n->kind = Ast::Member;
      n->op = m.text[0];
      n->at = m.at;
      n->args.push_back(std::move(p));
      p = std::move(n);
    }
    return p;
  }
  AstPtr primary(int d) {
    depth(d, peek());
    const Token& tok = next();
    auto n = std::make_unique<Ast>();
    n->at = tok.at;
    if (tok.kind == Token::Kind::Number) {
      n->kind = Ast::Number;
      n->number = tok.number;
      return n;
    }
    if (tok.kind == Token::Kind::Name) {
      n->name = tok.text;
      if (!peek().is("(")) {
        n->kind = Ast::Name;
        return n;
      }
      next();
      n->kind = Ast::Call;
      if (!peek().is(")")) {
        do {
          n->args.push_back(sum(d + 1));
        } while (accept(","));
      }
      expectPunct(")");
      return n;
    }
    if (tok.is("(")) {
      AstPtr first = sum(d + 1);
      if (accept(",")) {
        n->kind = Ast::Pair;
        n->args.push_back(std::move(first));
        n->args.push_back(sum(d + 1));
        expectPunct(")");
        return n;
      }
      expectPunct(")");
      return first;
    }
    fail(tok, "expected a number, a name or '('" + describe(tok));
  }

  const std::vector<Token>& t_;
  const std::string& file_;
  size_t k_ = 0;
};

}  // namespace mechsynth::multibody::linkage_detail
