#pragma once

// What a unit's C is written with (c_writer.cpp and each kind's codegen.cpp): its templates,
// rendered with the unit's name as {{N}}, and the numbers of the designs as C tables and
// literals that read back to the same doubles.

#include <Eigen/Core>
#include <kainjow/mustache.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace armctl::codegen::internal {

using TemplateData = kainjow::mustache::data;

/// A double as a C literal that reads back to the same double.
std::string Literal(double v);

/// A C initializer of a matrix ({...} rows of {...}, each row after the first on a line of its
/// own after `indent`), or of a vector when it has one column.
std::string Initializer(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::string& indent);

/// A matrix's rows for a comment: "  [   a    b]".
std::string MatrixText(const Eigen::Ref<const Eigen::MatrixXd>& M);

/// Text that goes into a C comment: printable ASCII only, and nothing that ends the comment
/// ("*/"), opens one ("/*") or forms a trigraph ("??").
std::string CommentSafe(std::string_view text);

/// Every line of CommentSafe(text) prefixed by " * " (a block comment's body).
std::string CommentLines(std::string_view text);

/// The C of one unit, whose symbols all start with `name`.
class UnitText {
 public:
  explicit UnitText(std::string name) : name_(std::move(name)) {}

  const std::string& name() const { return name_; }

  /// "static const NAME_real NAME_table[dims] = {...};".
  std::string Table(const std::string& table, const std::string& dims,
                    const Eigen::Ref<const Eigen::MatrixXd>& M) const;

  /// The same in double whatever the unit's precision (an MPC's QP data: its solver is double).
  std::string DoubleTable(const std::string& table, const std::string& dims,
                          const Eigen::Ref<const Eigen::MatrixXd>& M) const;

  /// One table of per-rule matrices: NAME_table[R][rows][cols].
  std::string RuleTable(const std::string& table, const std::vector<Eigen::MatrixXd>& mats) const;

  /// The template `name` (its path under src/codegen/templates/ or src/strategies/, without
  /// ".mustache": "unit.h", "linear/feedback.c") rendered with `data` and {{N}} the unit's
  /// name; values are inserted as they are (no escaping: they are C, made here).
  std::string Render(std::string_view template_name, TemplateData data) const;

 private:
  std::string name_;
};

/// The text of an embedded template (c_templates.cpp, generated from the .mustache files).
/// @throws armctl::InternalError for an unknown name.
std::string_view CTemplate(std::string_view name);

}  // namespace armctl::codegen::internal
