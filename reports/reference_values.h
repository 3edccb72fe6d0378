#pragma once
// Published values to hold a campaign against (configs/paper_values.json holds the paper's):
//   {"source": "...", "values": [{"quantity": "mu_c", "mu_s": 0.3, "stated": "0.34 ± 0.01"}, ...]}
// "stated" is the value as the source prints it: "V ± E", or "V" alone. A value printed
// without an error is uncertain by its rounding, half a unit of its last printed digit
// ("0.64": ± 0.005), so it is kept as text, not as a JSON number that would lose "0.10"'s
// last digit. quantity is a critical-table record (mu_c, phi_c, Z_c, ac_c, phi_J, Z_J,
// mu_c_fit) or a flowing-state scaling law (alpha, beta, xi).
#include <stdexcept>
#include <string>
#include <vector>

namespace flowarrest::reports {

// One line, "<file>: values[2].stated: ...": the file and the field at fault.
class ReferenceError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct ReferenceValue {
  std::string quantity;
  double mu_s = 0;
  std::string stated;  // as printed by the source
  double value = 0, error = 0;
  bool error_is_rounding = false;  // no error was printed: error is half the last digit
};

struct ReferenceSet {
  std::string source;
  std::vector<ReferenceValue> values;
};

ReferenceSet read_reference_values(const std::string& path);
ReferenceSet parse_reference_values(const std::string& text, const std::string& name_for_errors);

// "0.34 ± 0.01" -> 0.34, 0.01; "0.64" -> 0.64, 0.005 (rounding). Throws std::invalid_argument
// for anything else.
ReferenceValue parse_stated(const std::string& stated);

}  // namespace flowarrest::reports
