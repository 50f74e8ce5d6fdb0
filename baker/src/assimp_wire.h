// The copied Assimp scene (assimp_scene.h) as bytes, to cross from the
// importer's child process back to the baker (import_isolated.h), and read
// back with every count checked against the bytes that could hold it before
// anything is allocated, and every index checked against what it indexes.
// The reader never trusts the writer: what it accepts the evaluators
// (pose_assimp_model) can read without going out of bounds.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "assimp_scene.h"
#include "shellik/status.h"

namespace shellik::baker::detail {

// Appends `model` to `out`.
void write_assimp_model(const AssimpModel& model, std::vector<unsigned char>* out);

// Reads what write_assimp_model wrote; kCorruptAsset naming the field and
// its byte offset where the bytes are short, a count exceeds them, or an
// index is out of range. `file` is the name shown in messages. On failure
// *out is unchanged.
Status read_assimp_model(std::span<const unsigned char> bytes, const std::string& file, AssimpModel* out);

// The checks read_assimp_model makes of the indices (nodes, parents, bones,
// influences, seam leaders, targets, channels), on a model however it was
// made.
Status check_assimp_model(const AssimpModel& model, const std::string& file);

}  // namespace shellik::baker::detail
