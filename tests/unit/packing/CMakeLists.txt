# Unit tests of core/packing
