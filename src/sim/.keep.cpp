// Keeps the library non-empty while its directory has no sources yet.
namespace sharc::detail { [[maybe_unused]] static const int sim_keep = 0; }
