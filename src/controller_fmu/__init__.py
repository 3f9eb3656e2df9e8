"""Sources of the controller FMUs (CtcController, GpcController, RgpcController)."""
