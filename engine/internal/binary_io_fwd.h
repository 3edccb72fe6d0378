#pragma once
// Forward declarations for headers whose classes save and restore checkpoint state.
namespace flowarrest::engine::internal {
class BinaryWriter;
class BinaryReader;
}  // namespace flowarrest::engine::internal
