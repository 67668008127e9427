#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace strata {

// Edit distance (optimal string alignment, case-insensitive), used to suggest close matches
// for misspelled names.
std::size_t editDistance(std::string_view a, std::string_view b);

// The candidates closest to `name` (case-insensitive edit distance at most a third of the name's
// length, at least 1), best first, at most `limit` of them.
std::vector<std::string> closeMatches(std::string_view name,
                                      const std::vector<std::string>& candidates,
                                      std::size_t limit = 3);

// " (did you mean: A, B?)" or "" when nothing is close.
std::string didYouMean(std::string_view name, const std::vector<std::string>& candidates);

// Splits "proc.port" into {"proc", "port"} at the first dot; throws Error naming `what` if
// there is no dot or a side is empty.
std::pair<std::string, std::string> splitDotted(const std::string& text, const char* what);

// `text` on one line: newlines, tabs and other control characters written as escapes (\n, \t,
// \x01), so a message that quotes a user's name with a newline in it stays one line.
std::string oneLine(std::string_view text);

}  // namespace strata

namespace strata {
// Shortest decimal that reads back as the same double ("0.4", "1e-06", "580").
std::string formatNumber(double value);
}  // namespace strata
