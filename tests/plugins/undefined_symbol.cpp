// Test double: a library with an unresolved symbol, so dlopen(RTLD_NOW) fails with dlerror().
extern "C" int qnav_test_symbol_that_does_not_exist(int);
extern "C" __attribute__((visibility("default"))) int qnav_test_uses_missing_symbol(int x) {
  return qnav_test_symbol_that_does_not_exist(x);
}
