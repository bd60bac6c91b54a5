// map.json: parsed and validated; a map the reader accepts must write back to the same text
// it reads as: the format round-trips.
#include <cstdio>
#include <cstdlib>

#include "fuzz/fuzz_support.h"
#include "omniguide/nav/path_map.h"

using namespace omniguide;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Expected<nav::PathMap> map = nav::ParseMapJson(fuzz::AsText(data, size), "fuzz.json");
  if (!map) return 0;
  const std::string text = nav::ToJson(*map);
  const Expected<nav::PathMap> again = nav::ParseMapJson(text, "rewritten.json");
  if (!again || nav::ToJson(*again) != text) {
    std::fprintf(stderr, "map.json does not round-trip: %s\n",
                 again ? "text differs" : again.error().message.c_str());
    std::abort();
  }
  return 0;
}
