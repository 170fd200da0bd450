// make_assets --out DIR
//
// Writes the asset database (GenerateAssets, include/dishload/assets/generate.h) deterministically: the same
// bytes on every run, at any thread count. The committed copy is assets/ at the top of the source tree,
// made with `make_assets --out assets`; tests/assets/test_generate.cpp checks that it matches a fresh run.
#include <cstring>
#include <iostream>
#include <string>

#include "dishload/assets/generate.h"

int main(int argc, char** argv) {
  std::string out;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      out = argv[++i];
    } else {
      std::cerr << "usage: make_assets --out DIR\n";
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  if (out.empty()) {
    std::cerr << "usage: make_assets --out DIR\n";
    return 2;
  }
  try {
    std::cout << dishload::GenerateAssets(out);
  } catch (const std::exception& e) {
    std::cerr << "make_assets: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
