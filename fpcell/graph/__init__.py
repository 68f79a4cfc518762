"""fp-graph: sampling of redundant positioner axes × IK branches, node evaluation, graph arrays."""
