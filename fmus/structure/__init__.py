"""Structure unit: multibody inertia coupling, normal modes and modal dynamics (book 6.2)."""
