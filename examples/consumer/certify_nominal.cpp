// Load the embedded bantam preset, certify its nominal parameter point, print the verdict.
#include <cstdio>
#include <string>

#include <sjacert/sjacert.hpp>

int main() {
  const sjacert::Scenario scenario = sjacert::load_preset("bantam");
  const sjacert::CertificationResult result = sjacert::analyze(scenario, sjacert::nominal_point(scenario));
  std::printf("%s: %s\n%s\n", scenario.name.c_str(),
              result.status == sjacert::CertificationStatus::Certified ? "certified" : "not certified",
              result.message.c_str());
  std::printf("%s\n", sjacert::version_line().c_str());
  return 0;
}
