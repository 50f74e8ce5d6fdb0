// The bake description JSON (shellik-bake --description): parse_bake_description.
#include <cstddef>
#include <cstdint>
#include <string>

#include "shellik/baker/bake.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  shellik::baker::BakeDescription description;
  (void)shellik::baker::parse_bake_description(text, "fuzz.bake.json", &description);
  return 0;
}
