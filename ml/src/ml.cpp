// Placeholder translation unit until the forest lands.
namespace drilos::ml { int placeholder_symbol() { return 0; } }
