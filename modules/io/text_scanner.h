#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace strata {

// Reads a text file token by token (tokens are separated by blanks and line ends) and knows the
// line of every token, so that text-format readers can say where a file is wrong:
//   "VolumeSource: 'esp.dx': line 12: expected a number, got 'abc'".
class TextScanner {
public:
    // Reads the whole file; throws Error("<what>") without a prefix when it cannot: "file not
    // found", "not a regular file (a FIFO)", "cannot open the file", or a file larger than the
    // allocation limit (core/limits.h).
    static std::string readFile(const std::string& path);

    // `text` must outlive the scanner; its first line is line `firstLine` (text cut from the
    // middle of a file keeps the file's line numbers).
    explicit TextScanner(std::string_view text, std::size_t firstLine = 1)
        : text_(text), line_(firstLine) {}

    // The next token, or false at the end of the text.
    bool next(std::string_view& token);
    // The next token without consuming it.
    bool peek(std::string_view& token);
    // The rest of the current line (the whole line when called at its start), consuming its line
    // end; false at the end of the text. Line ends (\n, \r\n) are not part of it.
    bool nextLine(std::string_view& line);

    // Line of the token (or line) returned last, from 1.
    std::size_t line() const { return tokenLine_; }
    // Line where the next token would start (the last line at the end of the text).
    std::size_t lineAhead();
    // Byte offset just past what was consumed.
    std::size_t offset() const { return pos_; }

private:
    void skipBlanks();

    std::string_view text_;
    std::size_t pos_ = 0;
    std::size_t line_ = 1;       // line of text_[pos_]
    std::size_t tokenLine_ = 0;  // line of the last token
};

// The blank-separated words of one line; a word in double quotes may hold blanks (the quotes
// stay part of it: "\"a b\"").
std::vector<std::string_view> splitWords(std::string_view line);

// Parses a whole token as a number ("1.5", "-2e-3", "+4", "nan", "inf"); false otherwise.
bool parseNumber(std::string_view token, double& value);
// Parses a whole token as a decimal integer; false otherwise (also when it does not fit).
bool parseInteger(std::string_view token, long long& value);

// "'abc'" with the token cut to 20 characters, for messages.
std::string quoteToken(std::string_view token);

}  // namespace strata
