"""The four resolution methods; each module holds the mathematics of one."""
