#pragma once
// Forward declarations for headers whose classes save and restore checkpoint state.
namespace flowarrest::internal {
class BinaryWriter;
class BinaryReader;
}  // namespace flowarrest::internal
