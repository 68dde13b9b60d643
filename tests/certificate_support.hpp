#pragma once
// For the tests of certificates (they link multigoal_minlp): check_certificate with two
// workers, saying on stdout what it found.

#include <iostream>

#include "minlp/certificate_check.hpp"

namespace multigoal::test_support {

inline CertificateCheck check(const TreeCertificate& c) {
  CertificateCheckOptions o;
  o.jobs = 2;
  const CertificateCheck k = check_certificate(c, o);
  std::cout << (k.holds ? "holds" : "fails: " + k.failure) << "; " << k.orders_resolved << " orders re-solved\n";
  return k;
}

}  // namespace multigoal::test_support
