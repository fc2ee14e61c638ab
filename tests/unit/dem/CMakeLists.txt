# Unit tests of core/dem
