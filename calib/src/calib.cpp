// Placeholder translation unit until calibration lands.
namespace drilos::calib { int placeholder_symbol() { return 0; } }
