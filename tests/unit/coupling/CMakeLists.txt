# Unit tests of core/coupling
