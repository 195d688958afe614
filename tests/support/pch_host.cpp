// The host of the tests' precompiled header (tests/support/CMakeLists.txt): built only for it.
int main() { return 0; }
