"""Below the behaviours: the leaf base, the blackboard keys and the context every skill leaf runs with."""
