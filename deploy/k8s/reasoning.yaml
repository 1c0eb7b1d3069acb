# losae-reasoning: stateless, scaled on CPU.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: losae-reasoning
  labels: {app.kubernetes.io/name: losae-reasoning, app.kubernetes.io/part-of: losae}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: losae-reasoning}
  template:
    metadata:
      labels: {app.kubernetes.io/name: losae-reasoning, app.kubernetes.io/part-of: losae}
      annotations: {prometheus.io/scrape: "true", prometheus.io/port: "9103"}
    spec:
      securityContext: {runAsNonRoot: true, runAsUser: 10001, fsGroup: 10001}
      containers:
        - name: reasoning
          image: losae
          args: ["reasoning"]
          ports:
            - {name: grpc, containerPort: 50053}
            - {name: metrics, containerPort: 9103}
          env:
            - {name: LOSAE_TLS_CERT, value: /etc/losae/tls/tls.crt}
            - {name: LOSAE_TLS_KEY, value: /etc/losae/tls/tls.key}
            - {name: LOSAE_TLS_CLIENT_CA, value: /etc/losae/tls/ca.crt}
            - {name: LOSAE_TLS_CA, value: /etc/losae/tls/ca.crt}
            - {name: LOSAE_CACHE_PATH, value: /var/cache/losae/reasoning-cache.sqlite}
            - name: OPENAI_API_KEY
              valueFrom: {secretKeyRef: {name: losae-llm, key: api-key, optional: true}}
          resources:
            requests: {cpu: "250m", memory: 768Mi}
            limits: {memory: 2Gi}
          readinessProbe:
            exec: {command: ["/usr/local/bin/losae-entrypoint", "health"]}
            periodSeconds: 10
          livenessProbe:
            exec: {command: ["/usr/local/bin/losae-entrypoint", "health"]}
            initialDelaySeconds: 20
            periodSeconds: 20
          securityContext: {allowPrivilegeEscalation: false, readOnlyRootFilesystem: false}
          volumeMounts:
            - {name: tls, mountPath: /etc/losae/tls, readOnly: true}
            - {name: cache, mountPath: /var/cache/losae}
      volumes:
        - name: tls
          secret: {secretName: losae-tls}
        - name: cache
          emptyDir: {sizeLimit: 1Gi}
---
apiVersion: v1
kind: Service
metadata:
  name: losae-reasoning
  labels: {app.kubernetes.io/name: losae-reasoning, app.kubernetes.io/part-of: losae}
spec:
  selector: {app.kubernetes.io/name: losae-reasoning}
  ports:
    - {name: grpc, port: 50053, targetPort: grpc}
    - {name: metrics, port: 9103, targetPort: metrics}
---
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: losae-reasoning
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: losae-reasoning}
  minReplicas: 1
  maxReplicas: 4
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
