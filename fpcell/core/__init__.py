"""Shared foundations: errors and exit codes, SE(3) helpers, digests."""
