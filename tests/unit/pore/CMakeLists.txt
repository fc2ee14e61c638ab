# Unit tests of core/pore
