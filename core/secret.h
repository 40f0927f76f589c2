// Secrets: random identifiers (tokens, the dashboard's session ids and login
// codes, the shared artifact root's id) from the kernel's generator
// (getrandom(2), which blocks only before it is seeded at boot), and a
// comparison of them that takes no hint from where they differ.
#ifndef KICKOFF_CORE_SECRET_H_
#define KICKOFF_CORE_SECRET_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace kickoff {

// `bytes` random bytes as 2 * bytes lowercase hex digits. Aborts the process
// when the kernel gives none (no secret is better than a guessable one).
std::string RandomHex(size_t bytes);

// Compares without leaking where the first difference is.
bool ConstantTimeEquals(std::string_view a, std::string_view b);

}  // namespace kickoff

#endif  // KICKOFF_CORE_SECRET_H_
