"""Symbolic building blocks of the equations of motion, one physical concern per module.

The modules return SymPy expressions; :mod:`auvsym.model` assembles them into a Model.
"""
