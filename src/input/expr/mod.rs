//! TEMPORARY stand-in until the expression module lands.
#[derive(Debug, Clone)]
pub struct ExprError {
    pub offset: usize,
    pub len: usize,
    pub message: String,
    pub expected: Option<String>,
    pub hint: Option<String>,
}
#[derive(Debug, Clone)]
pub enum Value {
    Scalar(f64),
    PerAtom(Vec<f64>),
}
pub struct Expr(f64);
pub fn parse(s: &str) -> Result<Expr, ExprError> {
    s.trim().parse::<f64>().map(Expr).map_err(|_| ExprError {
        offset: 0,
        len: s.len(),
        message: "bad".into(),
        expected: None,
        hint: None,
    })
}
pub trait EvalContext {}
pub fn eval(e: &Expr, _ctx: &mut dyn EvalContext) -> Result<Value, ExprError> {
    Ok(Value::Scalar(e.0))
}
