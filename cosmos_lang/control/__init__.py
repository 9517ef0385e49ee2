"""Khatib's operational-space controller: the parameter level and the servo level."""

from cosmos_lang.control.model_terms import ModelTerms, ParameterEvaluator
from cosmos_lang.control.osc import OperationalSpaceController, ServoOutput, setpoint_row, table_rows

__all__ = ["ModelTerms", "OperationalSpaceController", "ParameterEvaluator", "ServoOutput", "setpoint_row", "table_rows"]
