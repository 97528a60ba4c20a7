#pragma once
// Escaping of stored text for each place it is shown or written. Strings in
// the store (an experiment's name, a placement, a fault, a scorer) come from
// files, other programs or other users, so none of them may drive the sink:
// a terminal escape sequence must not clear the operator's screen, a newline
// in a LaTeX comment must not start a live line (\input, \write18), a '|'
// must not add a Markdown column and a leading '=' must not become a
// spreadsheet formula. Every sink of stored text goes through one of these.
// Pure functions; thread-safe.
#include <string>
#include <string_view>

namespace bc::reports {

/// For a terminal: C0 and C1 control characters, DEL, bidirectional
/// overrides and bytes that are not UTF-8 become visible escapes (`\x1b`,
/// `\u202e`); a backslash becomes `\\` so an escape cannot be faked. Other
/// UTF-8 text is kept.
std::string TerminalText(std::string_view s);

/// For LaTeX text, including captions and `%` comments: the specials
/// # $ % & ~ _ ^ \ { } and | < > are written as commands that print them;
/// line breaks and other control characters become spaces (a newline would
/// end a comment, a blank line would end a paragraph); bytes that are not
/// UTF-8 become '?'.
std::string LatexText(std::string_view s);

/// For a Markdown table cell or heading: | (a new column), \, < > (raw
/// HTML, which can hide what follows) and & (entities) are backslash-escaped; line breaks and other
/// control characters become spaces, since a newline would end the table row; bytes that are not
/// UTF-8 become '?'.
std::string MarkdownText(std::string_view s);

/// For a CSV cell (RFC 4180 quoting): a cell that is not a number and starts
/// with = + - @, a tab or a carriage return is prefixed with a single quote
/// (OWASP's rule against formula injection), so -0.5 stays a number and
/// "=HYPERLINK(...)" stays text; a cell with , " or a line break is quoted.
/// Control characters other than tab and newline (and bytes that are not
/// UTF-8) become visible escapes as in TerminalText, since CSV is printed to
/// terminals too. A lone "-" (the missing-value mark) is kept.
std::string CsvCell(std::string_view s);

/// True for a plain decimal number: [+-]digits[.digits][e[+-]digits].
bool IsPlainNumber(std::string_view s);

}  // namespace bc::reports
