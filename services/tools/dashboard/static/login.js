// The login form: posts the password as JSON (with the header every change carries).
"use strict";
document.getElementById("login").addEventListener("submit", async (event) => {
  event.preventDefault();
  const problem = document.getElementById("login-problem");
  problem.hidden = true;
  const response = await fetch("/login", {
    method: "POST",
    headers: {"Content-Type": "application/json", "X-Heedful": "1"},
    body: JSON.stringify({password: document.getElementById("password").value}),
  });
  if (response.ok) {
    window.location.assign("/");
  } else {
    const wait = response.headers.get("Retry-After");
    problem.textContent = response.status === 401 ? "That password is not right."
      : response.status === 429 ? `Too many wrong passwords: try again in ${wait || "a few"} seconds.`
      : "Could not log in.";
    problem.hidden = false;
  }
});
