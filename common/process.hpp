#pragma once
/// Processes of this host, as the locks and run-id claims need them.

#include <string>

namespace dptune {

/// gethostname(2), or "unknown".
std::string ThisHost();

/// Whether process `pid` of this host is gone: no such process, or a zombie nobody reaped yet
/// (a killed run whose parent shell is gone waits as one until init reaps it).
bool ProcessGone(long long pid);

}  // namespace dptune
